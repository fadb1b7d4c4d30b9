// pomnet import: between room descriptions and the reference POM format, and
// calibrations of other tools into a room.
//   --room R --write-pom F   export the room's computed rectangles as a .pom
//   --pom F [--room R]       summarise a .pom; with a room, compare rectangles
//   --calibration F [--calibration F2] --room R --camera ID
//                            read an OpenCV YAML/XML/JSON calibration into a camera
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/calib3d.hpp>

#include "calibration_file.hpp"
#include "pomnet/config/room.hpp"
#include "pomnet/geometry.hpp"
#include "pomnet/pom_file.hpp"
#include "pomnet/options/options.hpp"
#include "pomnet/tools/commands.hpp"
#include "pomnet/tools/room_edit.hpp"

namespace pomnet::tools {
namespace {

constexpr const char* kUsage = R"(--room ROOM.textproto --write-pom OUT.pom [options]
       pomnet import --pom FILE.pom [--room ROOM.textproto]
       pomnet import --calibration FILE [--calibration FILE2] --room ROOM.textproto --camera ID [options])";

constexpr const char* kDescription = R"(Converts between pomnet room descriptions and the original POM program's
.pom configuration format, and reads calibrations made by other tools into a
camera of a room.)";

constexpr const char* kNotes = R"(With --calibration, the room file is rewritten (protobuf text format) only
when the changed room validates; comments and layout are not kept: the
previous file stays as ROOM.textproto.bak.)";

struct Options {
  std::string room;
  std::string write_pom;
  std::string pom;
  std::string input_view_format = "view-f%f-c%c.png";
  std::string result_format = "proba-f%f.dat";
  std::string result_view_format;
  std::optional<PomProcess> process;
  std::vector<std::string> calibration;
  std::string camera;
  double unit = 1;  // metres per unit of the files' translation
  std::optional<std::pair<int, int>> image_size;
  bool dry_run = false;
};

int usage_error(const std::string& message) {
  std::fprintf(stderr, "pomnet import: %s (see --help)\n", message.c_str());
  return 2;
}

PomFile room_to_pom(const config::Room& room, const Options& options) {
  const auto rectangles = geometry::pom_rectangles(room);
  const auto& first = room.cameras(0);
  PomFile pom;
  pom.view_width = static_cast<int>(first.view_width());
  pom.view_height = static_cast<int>(first.view_height());
  pom.nb_cameras = room.cameras_size();
  pom.nb_locations = rectangles.empty() ? 0 : static_cast<int>(rectangles[0].size());
  pom.rectangles = rectangles;
  const auto& f = room.fusion();
  pom.prior = f.prior();
  pom.sigma_image_density = f.sigma_image_density();
  pom.smoothing_coefficient = f.smoothing();
  pom.max_nb_solver_iterations = static_cast<int>(f.max_iterations());
  pom.error_max = f.tolerance();
  pom.nb_stable_error_for_convergence = static_cast<int>(f.stable_iterations());
  pom.proba_ignored = f.proba_ignored();
  pom.input_view_format = options.input_view_format;
  pom.result_format = options.result_format;
  pom.result_view_format = options.result_view_format;
  if (options.process) pom.processes.push_back(*options.process);
  return pom;
}

void print_summary(const PomFile& pom, const std::string& path) {
  std::printf("%s: %dx%d view, %d cameras, %d locations\n", path.c_str(), pom.view_width,
              pom.view_height, pom.nb_cameras, pom.nb_locations);
  for (int c = 0; c < pom.nb_cameras; ++c) {
    int visible = 0;
    for (const auto& r : pom.rectangles[c]) visible += r.visible() ? 1 : 0;
    std::printf("  camera %d: %d locations visible\n", c, visible);
  }
}

// Compares rectangles location by location: how many agree on visibility,
// and the largest bound difference among those visible in both.
int compare(const PomFile& pom, const config::Room& room) {
  const auto rectangles = geometry::pom_rectangles(room);
  if (static_cast<int>(rectangles.size()) != pom.nb_cameras ||
      (pom.nb_cameras > 0 && static_cast<int>(rectangles[0].size()) != pom.nb_locations)) {
    std::fprintf(stderr, "pomnet import: the room has %zu cameras and %zu cells, the .pom %d and %d\n",
                 rectangles.size(), rectangles.empty() ? 0 : rectangles[0].size(), pom.nb_cameras,
                 pom.nb_locations);
    return 1;
  }
  for (int c = 0; c < pom.nb_cameras; ++c) {
    int same_visibility = 0;
    int max_diff = 0;
    for (int k = 0; k < pom.nb_locations; ++k) {
      const PomRect& a = pom.rectangles[c][k];
      const PomRect& b = rectangles[c][k];
      if (a.visible() != b.visible()) continue;
      ++same_visibility;
      if (!a.visible()) continue;
      for (int d : {a.xmin - b.xmin, a.xmax - b.xmax, a.ymin - b.ymin, a.ymax - b.ymax})
        max_diff = std::max(max_diff, std::abs(d));
    }
    std::printf("  camera %d: visibility agrees on %d of %d locations, largest bound difference %d px\n",
                c, same_visibility, pom.nb_locations, max_diff);
  }
  return 0;
}

int import_calibration(const Options& options) {
  auto cal = read_calibration(options.calibration);
  if (!cal) {
    std::fprintf(stderr, "%s\n", cal.error().c_str());
    return 1;
  }
  for (const auto& note : cal->notes) std::fprintf(stderr, "warning: %s\n", note.c_str());
  auto edit = open_room_camera(options.room, options.camera);
  if (!edit) {
    std::fprintf(stderr, "%s\n", edit.error().c_str());
    return 1;
  }
  auto& camera = edit->camera();
  const std::string who = options.room + ": camera \"" + options.camera + "\"";
  // The image size the calibration belongs to.
  if (cal->image_size && options.image_size &&
      (cal->image_size->width != options.image_size->first ||
       cal->image_size->height != options.image_size->second)) {
    std::fprintf(
        stderr,
        "pomnet import: the calibration files give the image size %dx%d, --image-size %dx%d\n",
        cal->image_size->width, cal->image_size->height, options.image_size->first,
        options.image_size->second);
    return 1;
  }
  if (cal->image_size) {
    set_image_size(camera, *cal->image_size);
  } else if (options.image_size) {
    set_image_size(camera, {options.image_size->first, options.image_size->second});
  } else if (!camera.has_image_width() || !camera.has_image_height()) {
    std::fprintf(stderr,
                 "%s has no image_width/image_height and the calibration files give none: pass "
                 "--image-size WxH\n",
                 who.c_str());
    return 1;
  }
  if (cal->K) {
    set_intrinsics(camera, cv::Mat(*cal->K),
                   cal->distortion ? cv::Mat(*cal->distortion, true) : cv::Mat());
    if (!cal->distortion)
      std::printf("no distortion in the calibration files: camera \"%s\" has none now\n",
                  options.camera.c_str());
  }
  if (cal->rvec) {
    const cv::Vec3d t = *cal->tvec * options.unit;
    set_pose(camera, *cal->rvec, t);
    cv::Matx33d R;
    cv::Rodrigues(*cal->rvec, R);
    const cv::Vec3d c = -(R.t() * t);
    std::printf("camera centre in the room: (%.4f, %.4f, %.4f) m (tvec scaled by %g to metres)\n",
                c[0], c[1], c[2], options.unit);
  }
  if (Status s = finish_room_edit(*edit, options.dry_run, "pomnet import --calibration"); !s) {
    std::fprintf(stderr, "%s\n", s.message.c_str());
    return 1;
  }
  return 0;
}

int run(const Options& options) {
  if (!options.calibration.empty()) return import_calibration(options);

  std::optional<config::Room> room;
  if (!options.room.empty()) {
    auto loaded = config::load_room(options.room);
    if (!loaded) {
      std::fprintf(stderr, "%s\n", loaded.error().c_str());
      return 1;
    }
    room = std::move(loaded).value();
  }

  if (!options.write_pom.empty()) {
    if (!room) return usage_error("--write-pom needs --room");
    for (const auto* format : {&options.input_view_format, &options.result_format,
                               &options.result_view_format}) {
      if (const Status s = check_pom_format(*format); !s) return usage_error(s.message);
    }
    for (const auto& camera : room->cameras()) {
      if (camera.view_width() != room->cameras(0).view_width() ||
          camera.view_height() != room->cameras(0).view_height())
        return usage_error("the .pom format has one view size; camera '" + camera.id() +
                           "' differs from camera '" + room->cameras(0).id() + "'");
    }
    const PomFile pom = room_to_pom(*room, options);
    if (const Status s = write_pom_file(pom, options.write_pom); !s) {
      std::fprintf(stderr, "pomnet import: %s\n", s.message.c_str());
      return 1;
    }
    print_summary(pom, options.write_pom);
    return 0;
  }

  auto pom = read_pom_file(options.pom);
  if (!pom) {
    std::fprintf(stderr, "%s\n", pom.error().c_str());
    return 1;
  }
  print_summary(*pom, options.pom);
  return room ? compare(*pom, *room) : 0;
}

}  // namespace

int run_import(int argc, char** argv) {
  Options opts;
  CLI::App app{kDescription, "pomnet import"};
  options::setup(app, kUsage, kNotes);
  const std::string pom = ".pom files";
  app.add_option("--room", opts.room, "room description (protobuf text format)")->option_text("FILE");
  app.add_option("--write-pom", opts.write_pom,
                 "write the room's POM rectangles (computed from the\n"
                 "calibration and person model) and solver parameters\n"
                 "as a .pom file the original program reads")
      ->option_text("FILE")
      ->group(pom);
  app.add_option("--input-view-format", opts.input_view_format, "INPUT_VIEW_FORMAT of the written file")
      ->option_text("F")
      ->group(pom);
  app.add_option("--result-format", opts.result_format, "RESULT_FORMAT")->option_text("F")->group(pom);
  app.add_option("--result-view-format", opts.result_view_format, "RESULT_VIEW_FORMAT (default: none)")
      ->option_text("F")
      ->group(pom);
  app.add_option_function<std::vector<std::string>>(
         "--process",
         [&opts](const std::vector<std::string>& v) {
           std::string first = v.at(0), count = v.at(1);
           if (!options::whole(INT32_MIN, INT32_MAX)(first).empty() || !options::whole(0, INT32_MAX)(count).empty())
             throw CLI::ValidationError("--process", "needs two integers FIRST COUNT (COUNT >= 0)");
           opts.process = PomProcess{std::stoi(v[0]), std::stoi(v[1])};
         },
         "PROCESS line of the written file (default: none)")
      ->expected(2)
      ->option_text("FIRST COUNT")
      ->group(pom);
  app.add_option("--pom", opts.pom,
                 "read a .pom file and print a summary; with --room,\n"
                 "also compare its rectangles with the room's")
      ->option_text("FILE")
      ->group(pom);
  const std::string cal = "Calibrations";
  app.add_option("--calibration", opts.calibration,
                 "an OpenCV FileStorage calibration (YAML, XML or\n"
                 "JSON) to write into camera ID of --room; give it\n"
                 "twice for a pair of files, e.g. EPFL / Wildtrack's\n"
                 "intr_<cam>.xml (intrinsics) + extr_<cam>.xml (pose).\n"
                 "Keys read (top level, first alias found):\n"
                 "  camera_matrix | cameraMatrix | K      3x3\n"
                 "  distortion_coefficients | distCoeffs |\n"
                 "    dist_coeffs | D | dist              OpenCV order\n"
                 "  rvec (Rodrigues) | R (3x3), with tvec | t | T:\n"
                 "    room -> camera, as cv::solvePnP gives\n"
                 "  image_width + image_height | width + height\n"
                 "as OpenCV matrices, nested or flat lists, or\n"
                 "strings of numbers. What the files give replaces\n"
                 "the camera's; the rest is kept (a camera matrix\n"
                 "without distortion clears the distortion).")
      ->option_text("FILE")
      ->group(cal);
  app.add_option("--camera", opts.camera, "the camera to change; its block must exist")
      ->option_text("ID")
      ->group(cal);
  options::add_parsed(
      app, "--unit", "mm|cm|m",
      "unit of the files' translation; it is\nscaled to metres (Wildtrack's tvec is in cm)",
      [&opts](const std::string& u) {
        opts.unit = u == "m" ? 1 : u == "cm" ? 0.01 : u == "mm" ? 0.001 : 0;
        if (opts.unit == 0) return Status::error("is mm, cm or m, got '" + u + "'");
        return Status::ok_status();
      },
      "m")
      ->group(cal);
  options::add_parsed(app, "--image-size", "WxH",
                      "the calibrated image size, when the files do not\n"
                      "give it (default: the camera's image_width/height)",
                      [&opts](const std::string& sz) {
                        const auto x = sz.find_first_of("xX");
                        std::string w = sz.substr(0, x), h = x == std::string::npos ? "" : sz.substr(x + 1);
                        if (x == std::string::npos || !options::whole(1, 1000000)(w).empty() ||
                            !options::whole(1, 1000000)(h).empty())
                          return Status::error("needs WxH, e.g. 1920x1080, got '" + sz + "'");
                        opts.image_size = std::pair{std::stoi(w), std::stoi(h)};
                        return Status::ok_status();
                      })
      ->group(cal);
  app.add_flag("--dry-run", opts.dry_run, "print the changed camera, do not write the room")->group(cal);
  if (const auto code = options::parse(app, argc, argv)) return *code;
  const int modes =
      !opts.pom.empty() + !opts.write_pom.empty() + !opts.calibration.empty();
  if (modes != 1) return usage_error("give exactly one of --write-pom, --pom and --calibration");
  if (!opts.calibration.empty()) {
    if (opts.calibration.size() > 2)
      return usage_error("--calibration at most twice (intrinsics + extrinsics)");
    if (opts.room.empty()) return usage_error("--calibration needs --room");
    if (opts.camera.empty()) return usage_error("--calibration needs --camera");
  } else if (!opts.camera.empty() || opts.unit != 1 || opts.image_size ||
             opts.dry_run) {
    return usage_error("--camera, --unit, --image-size and --dry-run go with --calibration");
  }
  // Nothing may escape as an exception (an abort, exit 134): say what failed.
  try {
    return run(opts);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pomnet import: %s: %s\n",
                 opts.room.empty() ? opts.pom.c_str() : opts.room.c_str(), e.what());
    return 1;
  }
}

}  // namespace pomnet::tools
