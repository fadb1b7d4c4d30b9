// pomnet import: between room descriptions and the reference POM format.
//   --room R --write-pom F   export the room's computed rectangles as a .pom
//   --pom F [--room R]       summarise a .pom; with a room, compare rectangles
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>

#include "pomnet/config/room.hpp"
#include "pomnet/geometry.hpp"
#include "pomnet/pom_file.hpp"
#include "pomnet/tools/commands.hpp"

namespace pomnet::tools {
namespace {

constexpr const char* kHelp = R"(usage: pomnet import --room ROOM.textproto --write-pom OUT.pom [options]
       pomnet import --pom FILE.pom [--room ROOM.textproto]

Converts between pomnet room descriptions and the original POM program's
.pom configuration format.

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
  -h, --help                this text

Exit codes: 0 done, 1 bad input (the message names file and line), 2 bad usage.
)";

struct Options {
  std::string room;
  std::string write_pom;
  std::string pom;
  std::string input_view_format = "view-f%f-c%c.png";
  std::string result_format = "proba-f%f.dat";
  std::string result_view_format;
  std::optional<PomProcess> process;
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
                             arg == "--result-view-format";
    if (takes_value) {
      if (i + 1 >= argc) return usage_error(std::string(arg) + " needs a value");
      const char* v = argv[++i];
      if (arg == "--room") options.room = v;
      if (arg == "--write-pom") options.write_pom = v;
      if (arg == "--pom") options.pom = v;
      if (arg == "--input-view-format") options.input_view_format = v;
      if (arg == "--result-format") options.result_format = v;
      if (arg == "--result-view-format") options.result_view_format = v;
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
  if (options.pom.empty() == options.write_pom.empty())
    return usage_error("give exactly one of --write-pom and --pom");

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

}  // namespace pomnet::tools
