// pomnet calibrate intrinsics|extrinsics: calibrate a camera of a room file.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "calibrate.hpp"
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

std::optional<int> to_int(const std::string& s) {
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (end != s.c_str() + s.size() || errno == ERANGE || v < -1000000000L || v > 1000000000L)
    return std::nullopt;
  return static_cast<int>(v);
}

std::optional<cv::Size> to_size(const std::string& s) {
  const auto x = s.find_first_of("xX");
  if (x == std::string::npos) return std::nullopt;
  const auto w = to_int(s.substr(0, x));
  const auto h = to_int(s.substr(x + 1));
  if (!w || !h || *w <= 0 || *h <= 0) return std::nullopt;
  return cv::Size(*w, *h);
}

}  // namespace calibrate

namespace {

constexpr const char* kHelp =
    R"(usage: pomnet calibrate intrinsics --board COLSxROWS --square METRES --room FILE --camera ID (IMAGE... | VIDEO)
       pomnet calibrate extrinsics --room FILE --camera ID --points FILE.csv [--image FRAME --check OUT.png]

Calibrates one camera of a room description and writes the result into its
cameras { } block:
  intrinsics   image size, camera matrix and distortion, from chessboard
               images or a video (OpenCV calibrateCamera)
  extrinsics   the pose (rvec + tvec), from room points measured with a tape
               and found in a frame of the camera (OpenCV solvePnP)
Calibrate the intrinsics first: the extrinsics use them. To take an existing
calibration file (OpenCV YAML/XML/JSON) instead: pomnet import --calibration.

The room file is rewritten only when the changed room validates; comments are
not kept, the previous file stays as FILE.bak. `pomnet calibrate <step> --help`
lists each step's options.

Exit codes: 0 done, 1 bad input (the message names the file and what is wrong), 2 bad usage.
)";

}  // namespace

int run_calibrate(int argc, char** argv) {
  if (argc < 2) {
    std::fputs(kHelp, stderr);
    return 2;
  }
  const std::string_view step = argv[1];
  if (step == "-h" || step == "--help") {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (step == "intrinsics") return calibrate::run_intrinsics(argc - 1, argv + 1);
  if (step == "extrinsics") return calibrate::run_extrinsics(argc - 1, argv + 1);
  std::fprintf(stderr,
               "pomnet calibrate: unknown step '%s': intrinsics or extrinsics (see --help)\n",
               argv[1]);
  return 2;
}

}  // namespace pomnet::tools
