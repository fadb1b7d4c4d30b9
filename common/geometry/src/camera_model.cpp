#include "pomnet/geometry/camera_model.hpp"

#include <cmath>
#include <utility>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>

namespace pomnet::geometry {
namespace {

constexpr double kMinDepth = 1e-9;

bool valid_distortion_count(std::size_t n) {
  return n == 0 || n == 4 || n == 5 || n == 8 || n == 12 || n == 14;
}

// OpenCV's tilted-sensor matrix (calib3d/src/distortion_model.hpp).
Eigen::Matrix3d tilt_matrix(double tau_x, double tau_y) {
  const double cx = std::cos(tau_x), sx = std::sin(tau_x);
  const double cy = std::cos(tau_y), sy = std::sin(tau_y);
  Eigen::Matrix3d rot_x;
  rot_x << 1, 0, 0, 0, cx, sx, 0, -sx, cx;
  Eigen::Matrix3d rot_y;
  rot_y << cy, 0, -sy, 0, 1, 0, sy, 0, cy;
  const Eigen::Matrix3d rot_xy = rot_y * rot_x;
  Eigen::Matrix3d proj_z;
  proj_z << rot_xy(2, 2), 0, -rot_xy(0, 2), 0, rot_xy(2, 2), -rot_xy(1, 2), 0, 0, 1;
  return proj_z * rot_xy;
}

}  // namespace

Result<Pose> pose_from_look_at(const Eigen::Vector3d& position, const Eigen::Vector3d& look_at,
                               const Eigen::Vector3d& up) {
  const Eigen::Vector3d forward = look_at - position;
  if (!(forward.norm() > 1e-9)) return Status::error("look_at must differ from position");
  if (!(up.norm() > 1e-12)) return Status::error("up must not be zero");
  const Eigen::Vector3d z = forward.normalized();
  const Eigen::Vector3d x_raw = z.cross(up.normalized());
  if (!(x_raw.norm() > 1e-6)) return Status::error("up must not be parallel to the viewing direction");
  const Eigen::Vector3d x = x_raw.normalized();
  const Eigen::Vector3d y = z.cross(x);
  Pose pose;
  pose.R.row(0) = x.transpose();
  pose.R.row(1) = y.transpose();
  pose.R.row(2) = z.transpose();
  pose.t = -pose.R * position;
  return pose;
}

Pose pose_from_rvec_tvec(const Eigen::Vector3d& rvec, const Eigen::Vector3d& tvec) {
  Pose pose;
  const double angle = rvec.norm();
  pose.R = angle > 0 ? Eigen::AngleAxisd(angle, rvec / angle).toRotationMatrix()
                     : Eigen::Matrix3d::Identity();
  pose.t = tvec;
  return pose;
}

Result<Pose> pose_from_config(const config::Pose& pose) {
  const bool look = pose.has_position() || pose.has_look_at() || pose.has_up();
  const bool vecs = pose.rvec_size() > 0 || pose.tvec_size() > 0;
  if (look && vecs) return Status::error("pose: give either position + look_at or rvec + tvec, not both");
  if (!look && !vecs) return Status::error("pose: give position + look_at or rvec + tvec");
  auto v3 = [](const config::Vec3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); };
  if (look) {
    if (!pose.has_position()) return Status::error("pose.position: missing (needed with look_at)");
    if (!pose.has_look_at()) return Status::error("pose.look_at: missing (needed with position)");
    const Eigen::Vector3d up = pose.has_up() ? v3(pose.up()) : Eigen::Vector3d::UnitZ();
    auto p = pose_from_look_at(v3(pose.position()), v3(pose.look_at()), up);
    if (!p) return Status::error("pose: " + p.error());
    return p;
  }
  if (pose.rvec_size() != 3)
    return Status::error("pose.rvec: needs 3 values, got " + std::to_string(pose.rvec_size()));
  if (pose.tvec_size() != 3)
    return Status::error("pose.tvec: needs 3 values, got " + std::to_string(pose.tvec_size()));
  return pose_from_rvec_tvec({pose.rvec(0), pose.rvec(1), pose.rvec(2)},
                             {pose.tvec(0), pose.tvec(1), pose.tvec(2)});
}

Result<CameraModel> CameraModel::from_matrices(const Eigen::Matrix3d& K, std::vector<double> distortion,
                                               const Pose& pose, int image_width, int image_height,
                                               int view_width, int view_height, std::string id) {
  if (image_width <= 0 || image_height <= 0) return Status::error("image size must be > 0");
  if (view_width == 0) view_width = image_width;
  if (view_height == 0) view_height = image_height;
  if (view_width < 0 || view_height < 0) return Status::error("view size must be > 0");
  if (view_width > image_width || view_height > image_height)
    return Status::error("view size must not exceed the image size");
  if (!(K(0, 0) > 0) || !(K(1, 1) > 0)) return Status::error("fx and fy must be > 0");
  if (!valid_distortion_count(distortion.size()))
    return Status::error("distortion needs 0, 4, 5, 8, 12 or 14 coefficients, got " +
                         std::to_string(distortion.size()));
  for (double d : distortion)
    if (!std::isfinite(d)) return Status::error("distortion coefficients must be finite");
  CameraModel c;
  c.id_ = std::move(id);
  c.image_width_ = image_width;
  c.image_height_ = image_height;
  c.view_width_ = view_width;
  c.view_height_ = view_height;
  c.K_ = K;
  c.K_(0, 1) = c.K_(1, 0) = c.K_(2, 0) = c.K_(2, 1) = 0;  // no skew, as OpenCV
  c.K_(2, 2) = 1;
  c.has_distortion_ = false;
  for (std::size_t i = 0; i < distortion.size(); ++i) {
    c.distortion_[i] = distortion[i];
    if (distortion[i] != 0) c.has_distortion_ = true;
  }
  c.pose_ = pose;
  return c;
}

Result<CameraModel> CameraModel::from_config(const config::Camera& camera) {
  if (!camera.has_intrinsics()) return Status::error("intrinsics: missing");
  if (!camera.has_pose()) return Status::error("pose: missing");
  auto pose = pose_from_config(camera.pose());
  if (!pose) return pose.status();
  const auto& in = camera.intrinsics();
  Eigen::Matrix3d K;
  K << in.fx(), 0, in.cx(), 0, in.fy(), in.cy(), 0, 0, 1;
  const int vw = camera.has_view_width() ? static_cast<int>(camera.view_width()) : 0;
  const int vh = camera.has_view_height() ? static_cast<int>(camera.view_height()) : 0;
  if ((camera.has_view_width() && vw == 0) || (camera.has_view_height() && vh == 0))
    return Status::error("view size must be > 0");
  return from_matrices(K, {camera.distortion().begin(), camera.distortion().end()}, *pose,
                       static_cast<int>(camera.image_width()), static_cast<int>(camera.image_height()),
                       vw, vh, camera.id());
}

Eigen::Vector3d CameraModel::centre() const { return -pose_.R.transpose() * pose_.t; }

cv::Mat CameraModel::camera_matrix_cv() const {
  cv::Mat m(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m.at<double>(r, c) = K_(r, c);
  return m;
}

cv::Mat CameraModel::distortion_cv() const {
  if (!has_distortion_) return cv::Mat(1, 0, CV_64F);
  cv::Mat m(1, 14, CV_64F);
  for (int i = 0; i < 14; ++i) m.at<double>(0, i) = distortion_[static_cast<std::size_t>(i)];
  return m;
}

cv::Mat CameraModel::rvec_cv() const {
  const Eigen::AngleAxisd aa(pose_.R);
  const Eigen::Vector3d r = aa.axis() * aa.angle();
  return (cv::Mat_<double>(3, 1) << r.x(), r.y(), r.z());
}

cv::Mat CameraModel::tvec_cv() const {
  return (cv::Mat_<double>(3, 1) << pose_.t.x(), pose_.t.y(), pose_.t.z());
}

std::optional<Eigen::Vector2d> CameraModel::project_undistorted(const Eigen::Vector3d& world) const {
  const Eigen::Vector3d p = to_camera(world);
  if (!(p.z() > kMinDepth)) return std::nullopt;
  const double x = p.x() / p.z(), y = p.y() / p.z();
  return Eigen::Vector2d(K_(0, 0) * x + K_(0, 1) * y + K_(0, 2), K_(1, 1) * y + K_(1, 2));
}

std::optional<Eigen::Vector2d> CameraModel::project(const Eigen::Vector3d& world) const {
  const Eigen::Vector3d p = to_camera(world);
  if (!(p.z() > kMinDepth)) return std::nullopt;
  double x = p.x() / p.z(), y = p.y() / p.z();
  if (has_distortion_) {
    // OpenCV's model, as in cvProjectPoints2Internal.
    const auto& k = distortion_;
    const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
    const double a1 = 2 * x * y, a2 = r2 + 2 * x * x, a3 = r2 + 2 * y * y;
    const double cdist = 1 + k[0] * r2 + k[1] * r4 + k[4] * r6;
    const double icdist = 1 / (1 + k[5] * r2 + k[6] * r4 + k[7] * r6);
    double xd = x * cdist * icdist + k[2] * a1 + k[3] * a2 + k[8] * r2 + k[9] * r4;
    double yd = y * cdist * icdist + k[2] * a3 + k[3] * a1 + k[10] * r2 + k[11] * r4;
    if (k[12] != 0 || k[13] != 0) {
      const Eigen::Vector3d v = tilt_matrix(k[12], k[13]) * Eigen::Vector3d(xd, yd, 1);
      const double inv = v.z() != 0 ? 1 / v.z() : 1;
      xd = inv * v.x();
      yd = inv * v.y();
    }
    x = xd;
    y = yd;
  }
  return Eigen::Vector2d(K_(0, 0) * x + K_(0, 1) * y + K_(0, 2), K_(1, 1) * y + K_(1, 2));
}

Eigen::Vector2d CameraModel::to_view(const Eigen::Vector2d& full_pixel) const {
  const double sx = static_cast<double>(view_width_) / image_width_;
  const double sy = static_cast<double>(view_height_) / image_height_;
  return {(full_pixel.x() + 0.5) * sx - 0.5, (full_pixel.y() + 0.5) * sy - 0.5};
}

Eigen::Vector2d CameraModel::from_view(const Eigen::Vector2d& view_pixel) const {
  const double sx = static_cast<double>(view_width_) / image_width_;
  const double sy = static_cast<double>(view_height_) / image_height_;
  return {(view_pixel.x() + 0.5) / sx - 0.5, (view_pixel.y() + 0.5) / sy - 0.5};
}

Eigen::Vector2d CameraModel::undistort_pixel(const Eigen::Vector2d& distorted) const {
  if (!has_distortion_) return distorted;
  std::vector<cv::Point2d> in{{distorted.x(), distorted.y()}}, out;
  const cv::Mat K = camera_matrix_cv();
  cv::undistortPoints(in, out, K, distortion_cv(), cv::noArray(), K,
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12));
  return {out[0].x, out[0].y};
}

std::optional<Eigen::Vector3d> CameraModel::backproject_to_plane(const Eigen::Vector2d& undistorted_pixel,
                                                                 double height) const {
  const Eigen::Vector3d ray_cam = K_.inverse() * Eigen::Vector3d(undistorted_pixel.x(), undistorted_pixel.y(), 1);
  const Eigen::Vector3d dir = pose_.R.transpose() * ray_cam;
  const Eigen::Vector3d c = centre();
  if (std::abs(dir.z()) < 1e-12) return std::nullopt;
  const double s = (height - c.z()) / dir.z();
  if (!(s > 0)) return std::nullopt;
  return Eigen::Vector3d(c + s * dir);
}

Result<std::vector<CameraModel>> cameras_from_config(const config::Room& room) {
  std::vector<CameraModel> cameras;
  cameras.reserve(static_cast<std::size_t>(room.cameras_size()));
  for (int i = 0; i < room.cameras_size(); ++i) {
    auto c = CameraModel::from_config(room.cameras(i));
    if (!c) return Status::error("cameras[" + std::to_string(i) + "] (\"" + room.cameras(i).id() + "\"): " + c.error());
    cameras.push_back(std::move(*c));
  }
  return cameras;
}

}  // namespace pomnet::geometry
