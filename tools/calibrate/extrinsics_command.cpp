// pomnet calibrate extrinsics: measured room points and their pixels -> the
// pose (rvec + tvec) of one camera of a room file.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <string>
#include <vector>

#include "calibrate.hpp"
#include "pomnet/options/options.hpp"
#include "pomnet/tools/room_edit.hpp"

namespace pomnet::tools::calibrate {
namespace {

namespace fs = std::filesystem;

constexpr const char* kCommand = "extrinsics";
constexpr int kMinPoints = 4;

constexpr const char* kUsage = R"(--room FILE --camera ID --points FILE.csv
                                   [--image FRAME --check OUT.png] [--dry-run])";

constexpr const char* kDescription = R"(Finds the camera's pose from points of the room whose position you measured
and whose pixel you read in a frame of the camera: cv::solvePnP with the
camera's intrinsics and distortion from the room file (calibrate them first).
Prints each point's reprojection error and the RMS, then writes the pose into
the camera's block as rvec + tvec (OpenCV Rodrigues, room -> camera, metres),
replacing a position + look_at pose.)";

constexpr const char* kNotes = R"(Solver: SOLVEPNP_ITERATIVE; SQPNP, and IPPE when the points are coplanar, are
tried too (each refined by Levenberg-Marquardt); the lowest RMS wins.

The room file is rewritten (protobuf text format) only when the changed room
validates; comments and layout are not kept: the previous file stays as
FILE.bak.)";

struct Options {
  std::string room, camera, points, image, check;
  bool dry_run = false;
};

struct Solution {
  cv::Vec3d rvec, tvec;
  std::string method;
  double rms = 0;
  std::vector<cv::Point2d> reprojected;
  std::vector<double> errors;
};

struct Problem {
  std::vector<cv::Point3d> room;
  std::vector<cv::Point2d> pixels;
  cv::Mat K, distortion;
};

// Reprojection of a candidate pose; nullopt when a point falls behind the camera.
std::optional<Solution> evaluate(const Problem& p, cv::Vec3d rvec, cv::Vec3d tvec,
                                 std::string method) {
  cv::Matx33d R;
  cv::Rodrigues(rvec, R);
  for (const auto& x : p.room)
    if (!((R * cv::Vec3d(x.x, x.y, x.z) + tvec)[2] > 0)) return std::nullopt;
  Solution s;
  s.rvec = rvec;
  s.tvec = tvec;
  s.method = std::move(method);
  cv::projectPoints(p.room, rvec, tvec, p.K, p.distortion, s.reprojected);
  double sum = 0;
  for (std::size_t i = 0; i < p.room.size(); ++i) {
    s.errors.push_back(cv::norm(s.reprojected[i] - p.pixels[i]));
    sum += s.errors.back() * s.errors.back();
  }
  s.rms = std::sqrt(sum / static_cast<double>(p.room.size()));
  return s;
}

enum class Spread { volume, plane, line };

// How the room points spread: over a volume, on one plane, or on one line
// (or all at one point), relative to their extent.
Spread spread(const std::vector<cv::Point3d>& pts) {
  cv::Mat m(static_cast<int>(pts.size()), 3, CV_64F);
  cv::Point3d mean(0, 0, 0);
  for (const auto& q : pts) mean += q;
  mean *= 1.0 / static_cast<double>(pts.size());
  for (int i = 0; i < m.rows; ++i) {
    const auto d = pts[static_cast<std::size_t>(i)] - mean;
    m.at<double>(i, 0) = d.x;
    m.at<double>(i, 1) = d.y;
    m.at<double>(i, 2) = d.z;
  }
  const cv::Mat w = cv::SVD(m, cv::SVD::NO_UV).w;
  const double s0 = w.at<double>(0), s1 = w.rows > 1 ? w.at<double>(1) : 0,
               s2 = w.rows > 2 ? w.at<double>(2) : 0;
  if (!(s0 > 1e-9) || s1 < 1e-3 * s0) return Spread::line;
  return s2 < 1e-3 * s0 ? Spread::plane : Spread::volume;
}

std::optional<Solution> solve(const Problem& p, bool coplanar) {
  const cv::TermCriteria refine(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-12);
  std::optional<Solution> best;
  auto consider = [&](cv::Vec3d r, cv::Vec3d t, const char* method) {
    try {
      cv::Mat rm(r), tm(t);
      cv::solvePnPRefineLM(p.room, p.pixels, p.K, p.distortion, rm, tm, refine);
      r = cv::Vec3d(rm);
      t = cv::Vec3d(tm);
    } catch (const cv::Exception&) {
    }
    auto s = evaluate(p, r, t, method);
    if (s && (!best || s->rms < best->rms - 1e-12)) best = std::move(s);
  };
  try {
    cv::Vec3d r, t;
    if (cv::solvePnP(p.room, p.pixels, p.K, p.distortion, r, t, false, cv::SOLVEPNP_ITERATIVE))
      consider(r, t, "SOLVEPNP_ITERATIVE");
  } catch (const cv::Exception&) {
    // DLT needs 6 points off one plane; the others below do not.
  }
  struct Method {
    cv::SolvePnPMethod flag;
    const char* name;
    bool planar_only;
  };
  for (const Method& m : {Method{cv::SOLVEPNP_IPPE, "SOLVEPNP_IPPE", true},
                          Method{cv::SOLVEPNP_SQPNP, "SOLVEPNP_SQPNP", false}}) {
    if (m.planar_only && !coplanar) continue;
    try {
      std::vector<cv::Mat> rs, ts;
      cv::solvePnPGeneric(p.room, p.pixels, p.K, p.distortion, rs, ts, false, m.flag);
      for (std::size_t i = 0; i < rs.size(); ++i)
        consider(cv::Vec3d(rs[i]), cv::Vec3d(ts[i]), m.name);
    } catch (const cv::Exception&) {
    }
  }
  return best;
}

void print(const Problem& p, const std::vector<PointPair>& points, const Solution& s) {
  std::printf(
      "point  line          x          y          z          u          v   reproj u   reproj v   "
      "error px\n");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& q = points[i];
    const bool odd = s.errors[i] > 2.0 && s.errors[i] > 3 * s.rms;
    std::printf("%5zu %5d %10.4f %10.4f %10.4f %10.2f %10.2f %10.2f %10.2f %10.3f%s\n", i + 1,
                q.line, q.room.x, q.room.y, q.room.z, q.pixel.x, q.pixel.y, s.reprojected[i].x,
                s.reprojected[i].y, s.errors[i], odd ? "  <- check this point" : "");
  }
  std::printf("RMS reprojection error: %.4f px over %zu points (cv::solvePnP %s)\n", s.rms,
              p.room.size(), s.method.c_str());
  cv::Matx33d R;
  cv::Rodrigues(s.rvec, R);
  const cv::Vec3d centre = -(R.t() * s.tvec);
  std::printf("rvec: [%.9g, %.9g, %.9g]  tvec: [%.9g, %.9g, %.9g] m\n", s.rvec[0], s.rvec[1],
              s.rvec[2], s.tvec[0], s.tvec[1], s.tvec[2]);
  std::printf("camera centre in the room: (%.4f, %.4f, %.4f) m\n", centre[0], centre[1], centre[2]);
}

std::optional<int> parse(int argc, char** argv, Options& o) {
  CLI::App app{kDescription, "pomnet calibrate extrinsics"};
  options::setup(app, kUsage, kNotes);
  app.add_option("--room", o.room, "the room description (protobuf text format) to change")->option_text("FILE");
  app.add_option("--camera", o.camera,
                 "the camera: its cameras { id: \"ID\" } block must exist,\n"
                 "with image_width, image_height and intrinsics")
      ->option_text("ID");
  app.add_option("--points", o.points,
                 "one point per line: x,y,z,u,v = the room point (metres,\n"
                 "room frame: z up, floor z = 0) and its pixel in the\n"
                 "captured image (as the camera records it, distortion\n"
                 "included; not the POM view). Commas or spaces between\n"
                 "values; '#' starts a comment; a header line (x,y,z,u,v)\n"
                 "is allowed. At least 4 points, better 6 or more spread\n"
                 "over the view (e.g. floor tile corners, marks on walls)")
      ->option_text("FILE.csv");
  app.add_option("--image", o.image, "a frame of the camera (image_width x image_height) ...")->option_text("FRAME");
  app.add_option("--check", o.check,
                 "... over which to draw the room's floor grid (cell lines,\n"
                 "projected with the new pose and the distortion), the\n"
                 "measured pixels (green circles) and the reprojected room\n"
                 "points (red crosses), numbered as in the file; written\n"
                 "even when the room then fails to validate")
      ->option_text("OUT.png");
  app.add_flag("--dry-run", o.dry_run, "print the result, do not change the room file");
  if (const auto code = options::parse(app, argc, argv)) return code;
  if (o.room.empty()) return usage_error(kCommand, "--room FILE is required");
  if (o.camera.empty()) return usage_error(kCommand, "--camera ID is required");
  if (o.points.empty()) return usage_error(kCommand, "--points FILE.csv is required");
  if (o.image.empty() != o.check.empty())
    return usage_error(kCommand, "--image FRAME and --check OUT.png go together");
  return std::nullopt;
}

Status write_check(const Options& o, const CameraIntrinsics& in, const Solution& s,
                   const config::Grid& grid, const std::vector<PointPair>& points) {
  cv::Mat frame = cv::imread(o.image, cv::IMREAD_COLOR);
  if (frame.empty()) return Status::error(o.image + ": cannot read the image");
  if (frame.size() != in.image_size)
    return Status::error(o.image + ": the frame is " + std::to_string(frame.cols) + "x" +
                         std::to_string(frame.rows) + ", camera \"" + o.camera + "\" captures " +
                         std::to_string(in.image_size.width) + "x" +
                         std::to_string(in.image_size.height));
  Eigen::Matrix3d K;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) K(r, c) = in.K.at<double>(r, c);
  std::vector<double> dist(in.distortion.begin<double>(), in.distortion.end<double>());
  auto camera = geometry::CameraModel::from_matrices(
      K, dist,
      geometry::pose_from_rvec_tvec({s.rvec[0], s.rvec[1], s.rvec[2]},
                                    {s.tvec[0], s.tvec[1], s.tvec[2]}),
      in.image_size.width, in.image_size.height);
  if (!camera) return Status::error(o.room + ": camera \"" + o.camera + "\": " + camera.error());
  draw_check(frame, *camera, grid, points, s.reprojected);
  bool written = false;
  try {
    written = cv::imwrite(o.check, frame);
  } catch (const cv::Exception& e) {
    return Status::error(o.check + ": cannot write the check image: " + e.msg);
  }
  if (!written) return Status::error(o.check + ": cannot write the check image");
  return Status::ok_status();
}

}  // namespace

int run_extrinsics(int argc, char** argv) {
  Options o;
  if (auto done = parse(argc, argv, o)) return *done;
  auto points = read_points_csv(o.points);
  if (!points) return input_error(points.error());
  if (static_cast<int>(points->size()) < kMinPoints)
    return input_error(o.points + ": needs at least " + std::to_string(kMinPoints) +
                       " points, got " + std::to_string(points->size()));
  auto edit = open_room_camera(o.room, o.camera);
  if (!edit) return input_error(edit.error());
  auto intrinsics = camera_intrinsics(*edit);
  if (!intrinsics) return input_error(intrinsics.error());

  Problem p;
  p.K = intrinsics->K;
  p.distortion = intrinsics->distortion;
  const cv::Size size = intrinsics->image_size;
  for (const auto& q : *points) {
    p.room.push_back(q.room);
    p.pixels.push_back(q.pixel);
    if (q.pixel.x < -0.5 || q.pixel.y < -0.5 || q.pixel.x > size.width - 0.5 ||
        q.pixel.y > size.height - 0.5)
      std::fprintf(stderr,
                   "%s:%d: warning: pixel (%g, %g) is outside the %dx%d image of camera \"%s\"\n",
                   o.points.c_str(), q.line, q.pixel.x, q.pixel.y, size.width, size.height,
                   o.camera.c_str());
  }
  const Spread how = spread(p.room);
  if (how == Spread::line)
    return input_error(
        o.points +
        ": the room points lie on one line; the pose needs points spread over a plane "
        "(or better, not all on one plane)");
  const auto solution = solve(p, how == Spread::plane);
  if (!solution)
    return input_error(o.points +
                       ": cv::solvePnP found no pose with every point in front of camera \"" +
                       o.camera + "\" (check that each row's pixel belongs to its room point)");
  print(p, *points, *solution);

  if (!o.check.empty()) {
    if (Status s = write_check(o, *intrinsics, *solution, edit->room.grid(), *points); !s)
      return input_error(s.message);
    std::printf("wrote the check image %s\n", o.check.c_str());
  }

  set_pose(edit->camera(), solution->rvec, solution->tvec);
  if (Status s = finish_room_edit(*edit, o.dry_run, "pomnet calibrate extrinsics"); !s)
    return input_error(s.message);
  return 0;
}

}  // namespace pomnet::tools::calibrate
