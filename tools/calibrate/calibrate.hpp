#pragma once
// The parts of pomnet calibrate (private to tools/calibrate).
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pomnet/config/room.pb.h"
#include "pomnet/geometry/camera_model.hpp"
#include "pomnet/status.hpp"

namespace pomnet::tools::calibrate {

int run_intrinsics(int argc, char** argv);
int run_extrinsics(int argc, char** argv);

// Messages and numbers shared by both subcommands. `command` is e.g.
// "intrinsics"; usage_error prints "pomnet calibrate <command>: <message>
// (see --help)" and returns 2, input_error prints the message and returns 1.
int usage_error(const std::string& command, const std::string& message);
int input_error(const std::string& message);
// A number in a points file (the command lines use pomnet::options).
std::optional<double> to_double(const std::string& s);

// One row of a points file: room point (metres) and its pixel in the
// captured image; `line` is the 1-based line of the file.
struct PointPair {
  cv::Point3d room;
  cv::Point2d pixel;
  int line = 0;
};
// Reads "x,y,z,u,v" rows (commas, or spaces and tabs); blank lines, '#'
// comments and one header line before the first row are skipped. A bad row
// is an error "FILE:LINE: ...".
Result<std::vector<PointPair>> read_points_csv(const std::filesystem::path& path);

// Draws over `frame` the room's floor grid cell lines (projected with
// distortion, as the camera sees them), the measured pixels (circles) and
// the reprojected room points (crosses), all numbered.
void draw_check(cv::Mat& frame, const geometry::CameraModel& camera, const config::Grid& grid,
                const std::vector<PointPair>& points, const std::vector<cv::Point2d>& reprojected);

}  // namespace pomnet::tools::calibrate
