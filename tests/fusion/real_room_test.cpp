// Rooms as users calibrate them: poses from cv::solvePnP (rvec + tvec),
// cameras of two models with their own image and view sizes, lens
// distortion whose undistorted view has blank corners (no evidence), floor regions, and
// offline masks drawn on the raw (distorted) image. Each is loaded from a
// real file with load_room and run through RoomFusion.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pomnet/fusion/offline.hpp"
#include "pomnet/fusion/room_fusion.hpp"
#include "pomnet/geometry/view_mapper.hpp"
#include "pomnet/rle.hpp"
#include "../support/ideal_mask.hpp"

namespace pomnet::fusion {
namespace {

using pomnet::testing::ideal_mask;

constexpr TimeNs ms(double v) { return static_cast<TimeNs>(v * 1e6); }

// The rvec + tvec of a camera at `position` looking at `target` (what
// cv::solvePnP returns for it), as room-file text.
std::string rvec_pose(const Eigen::Vector3d& position, const Eigen::Vector3d& target) {
  const auto pose = geometry::pose_from_look_at(position, target);
  cv::Mat R(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R.at<double>(r, c) = pose->R(r, c);
  cv::Mat rvec;
  cv::Rodrigues(R, rvec);
  std::ostringstream out;
  out.precision(17);
  out << "pose { rvec: [" << rvec.at<double>(0) << ", " << rvec.at<double>(1) << ", " << rvec.at<double>(2)
      << "] tvec: [" << pose->t.x() << ", " << pose->t.y() << ", " << pose->t.z() << "] }";
  return out.str();
}

// A 6 x 5 m room: three cameras of two models (768x576 and 720x576, views
// of their own sizes), all posed by rvec + tvec; camera "c" has a strong
// pincushion distortion: its undistorted view (new camera matrix = K, as the
// edge undistorts) samples outside the captured image in the corners.
std::string mixed_room_text(const std::string& extra = {}) {
  std::ostringstream t;
  t << "id: \"mixed\"\n"
    << "grid { size_x: 6 size_y: 5 cell_size: 0.25 }\n"
    << "cameras { id: \"a\" image_width: 768 image_height: 576 view_width: 192 view_height: 144\n"
    << "  intrinsics { fx: 600 fy: 600 cx: 383.5 cy: 287.5 }\n  "
    << rvec_pose({-0.5, -0.5, 2.5}, {3, 2.5, 0.8}) << "\n}\n"
    << "cameras { id: \"b\" image_width: 720 image_height: 576 view_width: 180 view_height: 144\n"
    << "  intrinsics { fx: 560 fy: 600 cx: 359.5 cy: 287.5 }\n  "
    << rvec_pose({6.5, -0.5, 2.5}, {3, 2.5, 0.8}) << "\n}\n"
    << "cameras { id: \"c\" image_width: 768 image_height: 576 view_width: 192 view_height: 144\n"
    << "  intrinsics { fx: 420 fy: 420 cx: 383.5 cy: 287.5 }\n"
    << "  distortion: [0.28, 0.05, 0, 0, 0]\n  "
    << rvec_pose({3, 5.5, 2.5}, {3, 2, 0.8}) << "\n}\n"
    << extra;
  return t.str();
}

class TempDir {
 public:
  TempDir() : path_(std::filesystem::temp_directory_path() / ("pomnet-real-room-" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path write(const std::string& name, const std::string& text) const {
    std::ofstream(path_ / name) << text;
    return path_ / name;
  }

 private:
  std::filesystem::path path_;
};

config::Room load(const std::filesystem::path& file) {
  auto room = config::load_room(file);
  EXPECT_TRUE(room.ok()) << room.error();
  return room.ok() ? *room : config::Room{};
}

// One set of ideal masks, each at its camera's own view size.
std::vector<SetResult> solve_people(RoomFusion& fusion, const config::Room& room,
                                    const std::vector<Eigen::Vector2d>& people, TimeNs t) {
  std::vector<std::vector<std::uint8_t>> keep;
  for (int c = 0; c < room.cameras_size(); ++c) {
    const int w = static_cast<int>(room.cameras(c).view_width());
    const int h = static_cast<int>(room.cameras(c).view_height());
    const auto mask = ideal_mask(room, c, people);
    keep.push_back(rle::encode_mask(mask.data(), w, h, w));
    SilhouetteIn s{room.cameras(c).id(), t, 1, w, h, keep.back()};
    EXPECT_TRUE(fusion.add_silhouette(s, t + ms(1))) << room.cameras(c).id();
  }
  return fusion.poll(t + ms(5));
}

void expect_found(const SetResult& set, const std::vector<Eigen::Vector2d>& people, double within) {
  ASSERT_EQ(set.detections.size(), people.size());
  for (const auto& p : people) {
    double best = 1e9;
    for (const auto& d : set.detections)
      best = std::min(best, std::hypot(d.detection.position.x - p.x(), d.detection.position.y - p.y()));
    EXPECT_LT(best, within) << "nobody found near (" << p.x() << ", " << p.y() << ")";
  }
}

TEST(RealRoom, RvecPosesLoadAndGiveTheLookAtRectangles) {
  TempDir dir;
  const config::Room room = load(dir.write("mixed.textproto", mixed_room_text()));
  ASSERT_EQ(room.cameras_size(), 3);
  EXPECT_FALSE(room.cameras(0).pose().has_position()) << "defaults must not add a look-at pose to an rvec one";
  auto cameras = geometry::cameras_from_config(room);
  ASSERT_TRUE(cameras.ok()) << cameras.error();
  // The same camera given by look-at: the same rectangles.
  config::Room look = room;
  auto* pose = look.mutable_cameras(0)->mutable_pose();
  pose->Clear();
  pose->mutable_position()->set_x(-0.5);
  pose->mutable_position()->set_y(-0.5);
  pose->mutable_position()->set_z(2.5);
  pose->mutable_look_at()->set_x(3);
  pose->mutable_look_at()->set_y(2.5);
  pose->mutable_look_at()->set_z(0.8);
  auto validated = config::validate_room(look, "look");
  ASSERT_TRUE(validated.ok()) << validated.error();
  EXPECT_EQ(geometry::pom_rectangles(room)[0], geometry::pom_rectangles(*validated)[0]);
  // And it survives a round trip through text.
  EXPECT_TRUE(config::parse_room(config::room_to_text(room), "again").ok());
}

TEST(RealRoom, CamerasOfTwoModelsFindPeople) {
  TempDir dir;
  const config::Room room = load(dir.write("mixed.textproto", mixed_room_text()));
  dds::StatusRegistry status;
  auto fusion = RoomFusion::create(room, status);
  ASSERT_TRUE(fusion.ok()) << fusion.error();
  const std::vector<Eigen::Vector2d> people{{1.6, 1.4}, {4.1, 3.2}, {2.9, 3.9}};
  const auto sets = solve_people(**fusion, room, people, ms(1000));
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0].cameras_used.size(), 3u);
  expect_found(sets[0], people, 0.2);
  // A mask at another camera's size is refused, naming the camera.
  const auto mask = ideal_mask(room, 0, people);
  const auto bytes = rle::encode_mask(mask.data(), 192, 144, 192);
  SilhouetteIn wrong{"b", ms(2000), 2, 192, 144, bytes};
  EXPECT_FALSE((*fusion)->add_silhouette(wrong, ms(2001)));
  EXPECT_EQ(status.counter("dropped_wrong_size").value(), 1);
}

// The undistorted view of camera "c" has blank corners; they are no
// evidence: the valid region leaves them out, and people whose rectangles
// reach into them are still found.
TEST(RealRoom, BlankUndistortedCornersAreNoEvidence) {
  TempDir dir;
  const config::Room room = load(dir.write("mixed.textproto", mixed_room_text()));
  auto geometry = solver_geometry(room);
  ASSERT_TRUE(geometry.ok()) << geometry.error();
  ASSERT_EQ(geometry->camera_views.size(), 3u);
  EXPECT_TRUE(geometry->camera_views[0].valid.empty()) << "no distortion: every pixel is evidence";
  const auto& valid = geometry->camera_views[2].valid;
  ASSERT_EQ(valid.size(), 192u * 144u);
  EXPECT_EQ(valid[0], 0) << "the top-left corner of the undistorted view is blank";
  EXPECT_EQ(valid[192 * 144 - 1], 0);
  EXPECT_EQ(valid[72 * 192 + 96], 1) << "the centre holds image";
  std::size_t blank = 0;
  for (auto v : valid) blank += v == 0;
  EXPECT_GT(blank, 192u * 144u / 50) << "a strong distortion blanks more than 2 % of the view";
  EXPECT_LT(blank, 192u * 144u / 3);
  // The region is what the edge's own mapping leaves blank: a white captured
  // image through ViewMapper is black exactly there (the valid pixels white).
  auto cameras = geometry::cameras_from_config(room);
  const geometry::ViewMapper mapper((*cameras)[2]);
  const cv::Mat white(576, 768, CV_8UC1, cv::Scalar(255));
  const cv::Mat view = mapper.mask_to_view(white);
  for (int y = 0; y < 144; ++y)
    for (int x = 0; x < 192; ++x)
      if (valid[static_cast<std::size_t>(y) * 192 + x]) {
        ASSERT_EQ(view.at<std::uint8_t>(y, x), 255) << x << "," << y;
      }
  // With the region off, the corners would read as "nobody there"; both
  // find people in the middle of the room.
  dds::StatusRegistry status;
  auto fusion = RoomFusion::create(room, status);
  ASSERT_TRUE(fusion.ok()) << fusion.error();
  const std::vector<Eigen::Vector2d> people{{1.0, 3.8}, {5.0, 3.8}};
  const auto sets = solve_people(**fusion, room, people, ms(1000));
  ASSERT_EQ(sets.size(), 1u);
  expect_found(sets[0], people, 0.25);
}

TEST(RealRoom, UserValidMaskAtViewOrImageSize) {
  TempDir dir;
  // Camera "a" masks out its left half (a window), given at the image size.
  cv::Mat image_mask(576, 768, CV_8UC1, cv::Scalar(255));
  image_mask(cv::Rect(0, 0, 384, 576)).setTo(0);
  cv::imwrite((dir.path() / "a-valid.png").string(), image_mask);
  std::string text = mixed_room_text();
  text.insert(text.find("  intrinsics { fx: 600"), "  valid_mask: \"a-valid.png\"\n");
  const config::Room room = load(dir.write("masked.textproto", text));
  EXPECT_EQ(room.cameras(0).valid_mask(), (dir.path() / "a-valid.png").string()) << "resolved against the room file";
  auto geometry = solver_geometry(room);
  ASSERT_TRUE(geometry.ok()) << geometry.error();
  const auto& valid = geometry->camera_views[0].valid;
  ASSERT_EQ(valid.size(), 192u * 144u);
  EXPECT_EQ(valid[10 * 192 + 10], 0);
  EXPECT_EQ(valid[10 * 192 + 180], 1);
  // A mask of a size that fits neither is refused with file, line and field.
  cv::imwrite((dir.path() / "a-valid.png").string(), cv::Mat(100, 100, CV_8UC1, cv::Scalar(255)));
  auto bad = config::load_room(dir.path() / "masked.textproto");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().find("masked.textproto:"), std::string::npos) << bad.error();
  EXPECT_NE(bad.error().find("cameras[0].valid_mask"), std::string::npos) << bad.error();
  EXPECT_NE(bad.error().find("100x100 image fits neither the 192x144 view nor the 768x576"), std::string::npos)
      << bad.error();
  std::filesystem::remove(dir.path() / "a-valid.png");
  bad = config::load_room(dir.path() / "masked.textproto");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().find("cannot read"), std::string::npos) << bad.error();
}

TEST(RealRoom, FloorRegions) {
  TempDir dir;
  const std::string regions =
      "floor_regions { name: \"pillar\" kind: NOT_WALKABLE polygon: [2.5, 2.0, 3.5, 2.0, 3.5, 3.0, 2.5, 3.0] }\n"
      "floor_regions { name: \"corridor\" kind: NOT_SCORED polygon: [5, 0, 6, 0, 6, 5, 5, 5] }\n";
  const config::Room room = load(dir.write("regions.textproto", mixed_room_text(regions)));
  dds::StatusRegistry status;
  auto fusion = RoomFusion::create(room, status);
  ASSERT_TRUE(fusion.ok()) << fusion.error();
  // Someone in the corridor is solved but not reported.
  const std::vector<Eigen::Vector2d> people{{1.6, 1.4}, {5.5, 2.5}};
  const auto sets = solve_people(**fusion, room, people, ms(1000));
  ASSERT_EQ(sets.size(), 1u);
  expect_found(sets[0], {people[0]}, 0.2);
  EXPECT_EQ(status.counter("detections_not_scored").value(), 1);
  // The pillar's cells have probability 0.
  const auto grid = geometry::grid_from_config(room.grid());
  EXPECT_EQ(sets[0].probability[static_cast<std::size_t>(*grid.cell_at(3.0, 2.5))], 0.0);
  // Bad regions are named.
  auto bad = config::parse_room(mixed_room_text("floor_regions { kind: NOT_SCORED polygon: [0, 0, 1, 1] }\n"), "r");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().find("floor_regions[0].polygon: needs x, y pairs of at least 3 vertices, got 4 values"),
            std::string::npos)
      << bad.error();
  bad = config::parse_room(mixed_room_text("floor_regions { polygon: [0, 0, 1, 1, 1, 0] }\n"), "r");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().find("floor_regions[0].kind: required field is missing"), std::string::npos) << bad.error();
}

// A blob drawn on the raw image lands, in the view, where the undistorted
// projection says (within a pixel); only scaling it would miss by several.
TEST(RealRoom, RawMasksAreUndistortedAsTheEdgeDoes) {
  TempDir dir;
  const config::Room room = load(dir.write("mixed.textproto", mixed_room_text()));
  auto cameras = geometry::cameras_from_config(room);
  ASSERT_TRUE(cameras.ok());
  const auto& cam = (*cameras)[2];
  const geometry::ViewMapper mapper(cam);
  // Points of the room that the view shows far from its centre, where the
  // distortion is strong, but inside it.
  std::vector<Eigen::Vector3d> points;
  for (double x = 0.25; x < 6; x += 0.5)
    for (double y = 0.25; y < 5; y += 0.5)
      for (double z : {0.0, 1.6}) {
        const auto u = cam.project_undistorted({x, y, z});
        const auto d = cam.project({x, y, z});
        if (!u || !d || d->x() < 15 || d->x() > cam.image_width() - 15 || d->y() < 15 ||
            d->y() > cam.image_height() - 15)
          continue;
        const Eigen::Vector2d v = cam.to_view(*u);
        if (v.x() > 15 && v.x() < 177 && v.y() > 15 && v.y() < 129 && (v - Eigen::Vector2d(96, 72)).norm() > 60)
          points.emplace_back(x, y, z);
      }
  ASSERT_GE(points.size(), 2u);
  for (const Eigen::Vector3d& point : points) {
    const auto raw_px = cam.project(point);
    const auto ideal = cam.to_view(*cam.project_undistorted(point));
    ASSERT_TRUE(raw_px);
    cv::Mat raw(cam.image_height(), cam.image_width(), CV_8UC1, cv::Scalar(0));
    cv::circle(raw, cv::Point(static_cast<int>(std::lround(raw_px->x())), static_cast<int>(std::lround(raw_px->y()))),
               12, cv::Scalar(255), cv::FILLED);
    auto centroid = [](const cv::Mat& m) {
      const cv::Moments mo = cv::moments(m, true);
      return Eigen::Vector2d(mo.m10 / mo.m00, mo.m01 / mo.m00);
    };
    const Eigen::Vector2d mapped = centroid(mapper.mask_to_view(raw));
    cv::Mat scaled;
    cv::resize(raw, scaled, mapper.view_size(), 0, 0, cv::INTER_AREA);
    EXPECT_LT((mapped - ideal).norm(), 1.0) << "mapped " << mapped.transpose() << ", ideal " << ideal.transpose();
    EXPECT_GT((centroid(scaled) - ideal).norm(), 4.0) << "the test needs a point where distortion matters";
  }
}

// Offline masks drawn on the raw image (what a person detector or a
// labelling tool gives) are undistorted and scaled as the edge does; a mask
// whose size fits neither the view nor the image is an error naming the file.
TEST(RealRoom, OfflineRawImageMasks) {
  TempDir dir;
  const config::Room room = load(dir.write("mixed.textproto", mixed_room_text()));
  auto cameras = geometry::cameras_from_config(room);
  ASSERT_TRUE(cameras.ok());
  const std::vector<Eigen::Vector2d> people{{1.6, 1.4}, {4.1, 3.2}};
  // Raw masks: each person's cylinder drawn in the distorted captured image
  // (the convex hull of its projected samples).
  for (std::size_t c = 0; c < cameras->size(); ++c) {
    const auto& cam = (*cameras)[c];
    cv::Mat raw(cam.image_height(), cam.image_width(), CV_8UC1, cv::Scalar(0));
    for (const auto& p : people) {
      std::vector<cv::Point> outline;
      for (int level = 0; level < 2; ++level)
        for (int i = 0; i < 32; ++i) {
          const double a = 2 * M_PI * i / 32;
          const auto px = cam.project({p.x() + 0.25 * std::cos(a), p.y() + 0.25 * std::sin(a), level * 1.8});
          if (px) outline.emplace_back(static_cast<int>(std::lround(px->x())), static_cast<int>(std::lround(px->y())));
        }
      std::vector<cv::Point> hull;
      cv::convexHull(outline, hull);
      cv::fillConvexPoly(raw, hull, cv::Scalar(255));
    }
    std::filesystem::create_directories(dir.path() / "masks" / cam.id());
    cv::imwrite((dir.path() / "masks" / cam.id() / "000000.png").string(), raw);
  }
  dir.write("frames.csv", "frame,time_ns\n0,1000000000\n");
  OfflineInput input{dir.path() / "masks", dir.path() / "frames.csv", {}};
  auto run = [&](bool undistorted) {
    dds::StatusRegistry status;
    auto fusion = RoomFusion::create(room, status, FusionOptions{{}, false, {}});
    EXPECT_TRUE(fusion.ok());
    input.image_masks_undistorted = undistorted;
    std::ostringstream estimates;
    auto summary = run_offline(**fusion, input, estimates);
    EXPECT_TRUE(summary.ok()) << summary.error();
    return estimates.str();
  };
  // Each row: frame,time_ns,x,y,p,tag; both people within 0.2 m.
  const std::string rows = run(false);
  std::istringstream lines(rows);
  std::string line;
  std::getline(lines, line);  // header
  std::vector<Eigen::Vector2d> found;
  while (std::getline(lines, line)) {
    std::istringstream f(line);
    std::string field;
    std::vector<std::string> v;
    while (std::getline(f, field, ',')) v.push_back(field);
    ASSERT_GE(v.size(), 4u) << line;
    found.emplace_back(std::stod(v[2]), std::stod(v[3]));
  }
  ASSERT_EQ(found.size(), people.size()) << rows;
  for (const auto& p : people) {
    double best = 1e9;
    for (const auto& q : found) best = std::min(best, (p - q).norm());
    EXPECT_LT(best, 0.2) << rows;
  }
  cv::imwrite((dir.path() / "masks" / "b" / "000000.png").string(), cv::Mat(100, 90, CV_8UC1, cv::Scalar(0)));
  dds::StatusRegistry status;
  auto fusion = RoomFusion::create(room, status);
  std::ostringstream estimates;
  auto failed = run_offline(**fusion, input, estimates);
  ASSERT_FALSE(failed.ok());
  EXPECT_NE(failed.error().find("masks/b/000000.png: 90x100 mask fits neither camera 'b''s 180x144 view nor its "
                                "720x576 image"),
            std::string::npos)
      << failed.error();
}

}  // namespace
}  // namespace pomnet::fusion
