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
#include "pomnet/tools/commands.hpp"
#include "pomnet/tools/room_edit.hpp"

namespace pomnet::tools {
namespace {

constexpr const char* kHelp = R"(usage: pomnet import --room ROOM.textproto --write-pom OUT.pom [options]
       pomnet import --pom FILE.pom [--room ROOM.textproto]
       pomnet import --calibration FILE [--calibration FILE2] --room ROOM.textproto --camera ID [options]

Converts between pomnet room descriptions and the original POM program's
.pom configuration format, and reads calibrations made by other tools into a
camera of a room.

  --room FILE               room description (protobuf text format)
  --write-pom FILE          write the room's POM rectangles (computed from the
                            calibration and person model) and solver parameters
                            as a .pom file the original program reads
  --input-view-format F     INPUT_VIEW_FORMAT of the written file
                            (default view-f%f-c%c.png)
  --result-format F         RESULT_FORMAT (default proba-f%f.dat)
  --result-view-format F    RESULT_VIEW_FORMAT (default: none)
  --process FIRST COUNT     PROCESS line of the written file (default: none)
  --pom FILE                read a .pom file and print a summary; with --room,
                            also compare its rectangles with the room's

  --calibration FILE        an OpenCV FileStorage calibration (YAML, XML or
                            JSON) to write into camera ID of --room; give it
                            twice for a pair of files, e.g. EPFL / Wildtrack's
                            intr_<cam>.xml (intrinsics) + extr_<cam>.xml (pose).
                            Keys read (top level, first alias found):
                              camera_matrix | cameraMatrix | K      3x3
                              distortion_coefficients | distCoeffs |
                                dist_coeffs | D | dist              OpenCV order
                              rvec (Rodrigues) | R (3x3), with tvec | t | T:
                                room -> camera, as cv::solvePnP gives
                              image_width + image_height | width + height
                            as OpenCV matrices, nested or flat lists, or
                            strings of numbers. What the files give replaces
                            the camera's; the rest is kept (a camera matrix
                            without distortion clears the distortion).
  --camera ID               the camera to change; its block must exist
  --unit mm|cm|m            unit of the files' translation (default m); it is
                            scaled to metres (Wildtrack's tvec is in cm)
  --image-size WxH          the calibrated image size, when the files do not
                            give it (default: the camera's image_width/height)
  --dry-run                 print the changed camera, do not write the room
  The room file is rewritten (protobuf text format) only when the changed room
  validates; comments and layout are not kept: the previous file stays as
  ROOM.textproto.bak.

  -h, --help                this text

Exit codes: 0 done, 1 bad input (the message names file and line or key), 2 bad usage.
)";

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

std::optional<int> to_int(const char* s) {
  char* end = nullptr;
  const long v = std::strtol(s, &end, 10);
  if (end == s || *end != '\0') return std::nullopt;
  return static_cast<int>(v);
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
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      std::fputs(kHelp, stdout);
      return 0;
    }
    const bool takes_value = arg == "--room" || arg == "--write-pom" || arg == "--pom" ||
                             arg == "--input-view-format" || arg == "--result-format" ||
                             arg == "--result-view-format" || arg == "--calibration" ||
                             arg == "--camera" || arg == "--unit" || arg == "--image-size";
    if (takes_value) {
      if (i + 1 >= argc) return usage_error(std::string(arg) + " needs a value");
      const char* v = argv[++i];
      if (arg == "--room") options.room = v;
      if (arg == "--write-pom") options.write_pom = v;
      if (arg == "--pom") options.pom = v;
      if (arg == "--input-view-format") options.input_view_format = v;
      if (arg == "--result-format") options.result_format = v;
      if (arg == "--result-view-format") options.result_view_format = v;
      if (arg == "--calibration") options.calibration.emplace_back(v);
      if (arg == "--camera") options.camera = v;
      if (arg == "--unit") {
        const std::string_view u = v;
        options.unit = u == "m" ? 1 : u == "cm" ? 0.01 : u == "mm" ? 0.001 : 0;
        if (options.unit == 0) return usage_error("--unit is mm, cm or m, got '" + std::string(u) + "'");
      }
      if (arg == "--image-size") {
        const std::string sz = v;
        const auto x = sz.find_first_of("xX");
        const auto w = x == std::string::npos ? std::nullopt : to_int(sz.substr(0, x).c_str());
        const auto h = x == std::string::npos ? std::nullopt : to_int(sz.substr(x + 1).c_str());
        if (!w || !h || *w <= 0 || *h <= 0)
          return usage_error("--image-size needs WxH, e.g. 1920x1080, got '" + sz + "'");
        options.image_size = std::pair{*w, *h};
      }
    } else if (arg == "--dry-run") {
      options.dry_run = true;
    } else if (arg == "--process") {
      if (i + 2 >= argc) return usage_error("--process needs FIRST and COUNT");
      const auto first = to_int(argv[++i]);
      const auto count = to_int(argv[++i]);
      if (!first || !count || *count < 0) return usage_error("--process needs two integers");
      options.process = PomProcess{*first, *count};
    } else {
      return usage_error("unknown option '" + std::string(arg) + "'");
    }
  }
  const int modes =
      !options.pom.empty() + !options.write_pom.empty() + !options.calibration.empty();
  if (modes != 1) return usage_error("give exactly one of --write-pom, --pom and --calibration");
  if (!options.calibration.empty()) {
    if (options.calibration.size() > 2)
      return usage_error("--calibration at most twice (intrinsics + extrinsics)");
    if (options.room.empty()) return usage_error("--calibration needs --room");
    if (options.camera.empty()) return usage_error("--calibration needs --camera");
  } else if (!options.camera.empty() || options.unit != 1 || options.image_size ||
             options.dry_run) {
    return usage_error("--camera, --unit, --image-size and --dry-run go with --calibration");
  }
  // Nothing may escape as an exception (an abort, exit 134): say what failed.
  try {
    return run(options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pomnet import: %s: %s\n",
                 options.room.empty() ? options.pom.c_str() : options.room.c_str(), e.what());
    return 1;
  }
}

}  // namespace pomnet::tools
