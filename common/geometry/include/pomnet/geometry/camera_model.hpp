#pragma once
// A calibrated camera: OpenCV pinhole model with distortion, pose mapping room
// coordinates to camera coordinates (X_cam = R * X_room + t; camera z forward,
// x right, y down, as in OpenCV).
//
// Pixel coordinates follow OpenCV: the centre of pixel (i, j) is at (i, j),
// the image spans [-0.5, W - 0.5] x [-0.5, H - 0.5].
//
// Three images are involved:
//  - the captured ("full", distorted) image, image_width x image_height;
//  - the undistorted full image, the captured image passed through
//    cv::undistort(img, out, K(), distortion_cv()) (new camera matrix = K),
//    in which a point projects with the ideal pinhole K [R|t];
//  - the POM view, the undistorted full image resized to view_width x
//    view_height (cv::resize convention: view = (full + 0.5) * s - 0.5 with
//    s = view / image size). POM rectangles and silhouettes live here.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "pomnet/config/room.pb.h"
#include "pomnet/status.hpp"

namespace pomnet::geometry {

struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // room -> camera rotation
  Eigen::Vector3d t = Eigen::Vector3d::Zero();      // room -> camera translation, metres
};

// The pose of a camera at `position` looking at `look_at`, with `up` (room
// frame, default +z) pointing up in the image: camera z = normalised
// (look_at - position), x = z x up (right), y = z x x (down). Fails when
// position == look_at or up is parallel to the viewing direction.
Result<Pose> pose_from_look_at(const Eigen::Vector3d& position, const Eigen::Vector3d& look_at,
                               const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());
// OpenCV rvec (Rodrigues) + tvec.
Pose pose_from_rvec_tvec(const Eigen::Vector3d& rvec, const Eigen::Vector3d& tvec);
// Either form of a config::Pose (exactly one must be set).
Result<Pose> pose_from_config(const config::Pose& pose);

class CameraModel {
 public:
  // From a camera of the room description; view size defaults to image size.
  // Fails with a message naming the field when the camera is incomplete or
  // impossible (load_room has already checked a loaded room).
  static Result<CameraModel> from_config(const config::Camera& camera);
  // From raw matrices (K's skew is ignored, as OpenCV does). distortion: 0, 4, 5, 8, 12 or 14 OpenCV coefficients
  // (k1 k2 p1 p2 [k3 [k4 k5 k6 [s1 s2 s3 s4 [tau_x tau_y]]]]). view size 0 =
  // image size.
  static Result<CameraModel> from_matrices(const Eigen::Matrix3d& K, std::vector<double> distortion,
                                           const Pose& pose, int image_width, int image_height,
                                           int view_width = 0, int view_height = 0,
                                           std::string id = {});

  const std::string& id() const { return id_; }
  int image_width() const { return image_width_; }
  int image_height() const { return image_height_; }
  int view_width() const { return view_width_; }
  int view_height() const { return view_height_; }
  const Eigen::Matrix3d& K() const { return K_; }
  // Always 14 values, zero-padded (OpenCV order).
  const std::vector<double>& distortion() const { return distortion_; }
  const Eigen::Matrix3d& R() const { return pose_.R; }
  const Eigen::Vector3d& t() const { return pose_.t; }
  const Pose& pose() const { return pose_; }
  // Camera centre in the room frame, -R^T t.
  Eigen::Vector3d centre() const;
  // For OpenCV calls: K as 3x3 CV_64F, distortion as 1x14 CV_64F
  // (1x0 when there is none), rvec and tvec as 3x1 CV_64F.
  cv::Mat camera_matrix_cv() const;
  cv::Mat distortion_cv() const;
  cv::Mat rvec_cv() const;
  cv::Mat tvec_cv() const;

  // A room point in camera coordinates.
  Eigen::Vector3d to_camera(const Eigen::Vector3d& world) const { return pose_.R * world + pose_.t; }
  // Pixel in the captured (distorted) full image, as cv::projectPoints gives;
  // nullopt when the point is not in front of the camera (z_cam <= 1e-9 m).
  // The pixel may lie outside the image.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& world) const;
  // Pixel in the undistorted full image (ideal pinhole K [R|t]); nullopt when
  // not in front of the camera.
  std::optional<Eigen::Vector2d> project_undistorted(const Eigen::Vector3d& world) const;
  // A full-image pixel (undistorted) in POM view pixels, and back.
  Eigen::Vector2d to_view(const Eigen::Vector2d& full_pixel) const;
  Eigen::Vector2d from_view(const Eigen::Vector2d& view_pixel) const;
  // Captured-image pixel -> undistorted full-image pixel (iterative, as
  // cv::undistortPoints with P = K).
  Eigen::Vector2d undistort_pixel(const Eigen::Vector2d& distorted) const;
  // Where the ray through an undistorted full-image pixel meets the plane
  // z = height (room frame); nullopt when it does not (parallel, or behind).
  std::optional<Eigen::Vector3d> backproject_to_plane(const Eigen::Vector2d& undistorted_pixel,
                                                      double height = 0.0) const;

 private:
  CameraModel() = default;
  std::string id_;
  int image_width_ = 0;
  int image_height_ = 0;
  int view_width_ = 0;
  int view_height_ = 0;
  Eigen::Matrix3d K_ = Eigen::Matrix3d::Identity();
  std::vector<double> distortion_ = std::vector<double>(14, 0.0);
  bool has_distortion_ = false;
  Pose pose_;
};

// The cameras of a room, in order. Fails on the first impossible camera.
Result<std::vector<CameraModel>> cameras_from_config(const config::Room& room);

}  // namespace pomnet::geometry
