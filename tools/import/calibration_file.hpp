#pragma once
// Calibration files of other tools, for pomnet import --calibration: OpenCV
// FileStorage YAML, XML or JSON (what cv::FileStorage reads), e.g. OpenCV's
// calibration sample output, or the EPFL / Wildtrack pair intr_<cam>.xml +
// extr_<cam>.xml.
//
// Keys, each taken at the top level, the first alias found:
//   camera matrix  camera_matrix, cameraMatrix, K            3x3 (matrix,
//                  nested [[..],[..],[..]] or 9 flat numbers)
//   distortion     distortion_coefficients, distCoeffs, dist_coeffs, D, dist
//                  0, 4, 5, 8, 12 or 14 numbers, OpenCV order
//   rotation       rvec (3 numbers, Rodrigues) or R (3x3 rotation matrix)
//   translation    tvec, t or T (3 numbers, in the file's unit)
//   image size     image_width + image_height, or width + height
// Numbers may be an OpenCV matrix (!!opencv-matrix, type_id="opencv-matrix"),
// a sequence (nested or flat), or a string of numbers ("1.8 0.3 -0.2").

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pomnet/status.hpp"

namespace pomnet::tools {

struct Calibration {
  std::optional<cv::Matx33d> K;
  std::optional<std::vector<double>> distortion;
  std::optional<cv::Vec3d> rvec;
  std::optional<cv::Vec3d> tvec;  // in the file's unit
  std::optional<cv::Size> image_size;
  std::vector<std::string> notes;  // warnings worth printing (e.g. skew ignored)
};

// Reads one or more files into one Calibration. Each item must come from one
// file; a file with none of the keys, a malformed value, a rotation without
// translation (or the reverse), a distortion without a camera matrix or an
// item given twice is an error naming the file and the key.
Result<Calibration> read_calibration(const std::vector<std::string>& paths);

}  // namespace pomnet::tools
