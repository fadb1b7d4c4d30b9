// pomnet calibrate intrinsics|extrinsics: calibrate a camera of a room file.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "calibrate.hpp"
#include "pomnet/options/options.hpp"
#include "pomnet/tools/commands.hpp"

namespace pomnet::tools {
namespace calibrate {

int usage_error(const std::string& command, const std::string& message) {
  std::fprintf(stderr, "pomnet calibrate %s: %s (see pomnet calibrate %s --help)\n",
               command.c_str(), message.c_str(), command.c_str());
  return 2;
}

int input_error(const std::string& message) {
  std::fprintf(stderr, "%s\n", message.c_str());
  return 1;
}

std::optional<double> to_double(const std::string& s) {
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace calibrate

namespace {

constexpr const char* kUsage =
    R"(intrinsics --board COLSxROWS --square METRES --room FILE --camera ID (IMAGE... | VIDEO)
       pomnet calibrate extrinsics --room FILE --camera ID --points FILE.csv [--image FRAME --check OUT.png])";

constexpr const char* kDescription = R"(Calibrates one camera of a room description and writes the result into its
cameras { } block:
  intrinsics   image size, camera matrix and distortion, from chessboard
               images or a video (OpenCV calibrateCamera)
  extrinsics   the pose (rvec + tvec), from room points measured with a tape
               and found in a frame of the camera (OpenCV solvePnP)
Calibrate the intrinsics first: the extrinsics use them. To take an existing
calibration file (OpenCV YAML/XML/JSON) instead: pomnet import --calibration.

The room file is rewritten only when the changed room validates; comments are
not kept, the previous file stays as FILE.bak. `pomnet calibrate <step> --help`
lists each step's options.)";

}  // namespace

int run_calibrate(int argc, char** argv) {
  CLI::App app{kDescription, "pomnet calibrate"};
  options::setup(app, kUsage);
  // Each step parses its own options, --help included.
  app.add_subcommand("intrinsics", "image size, camera matrix and distortion from a chessboard")
      ->prefix_command()
      ->set_help_flag();
  app.add_subcommand("extrinsics", "the pose from measured room points")->prefix_command()->set_help_flag();
  app.require_subcommand(1);
  if (const auto code = options::parse(app, argc, argv)) return *code;
  const std::string_view step = argv[1];
  if (step == "intrinsics") return calibrate::run_intrinsics(argc - 1, argv + 1);
  return calibrate::run_extrinsics(argc - 1, argv + 1);
}

}  // namespace pomnet::tools
