#pragma once
// A constant-velocity Kalman filter on the floor plane with position
// measurements (Bar-Shalom, Li & Kirubarajan, "Estimation with Applications to
// Tracking and Navigation", 2001, section 6.2: the continuous white-noise
// acceleration model). State [x, y, vx, vy] in m and m/s; process noise of
// spectral density q (m^2/s^3) per axis:
//   F(dt) = [I dt*I; 0 I],  Q(dt) = q [dt^3/3 I, dt^2/2 I; dt^2/2 I, dt I].

#include <Eigen/Core>

namespace pomnet::track {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;
using Vec4 = Eigen::Vector4d;
using Mat4 = Eigen::Matrix4d;

// A position and its covariance.
struct Gaussian2 {
  Vec2 mean = Vec2::Zero();
  Mat2 cov = Mat2::Identity();
};

class ConstantVelocityKalman {
 public:
  // At (x, y) with position variance pos_var and velocity variance vel_var
  // (per axis, m^2 and m^2/s^2), velocity 0.
  ConstantVelocityKalman(double x, double y, double pos_var, double vel_var);

  // Moves the state dt seconds ahead (dt >= 0; a negative dt is taken as 0).
  void predict(double dt, double q);

  // Where the position is expected dt seconds from the current state, without
  // changing it. dt may be negative (a reading a little older than the
  // state): the mean follows F(dt), the covariance F(dt) P F(dt)' + Q(|dt|),
  // which stays positive definite.
  Gaussian2 position_at(double dt, double q) const;

  // The squared Mahalanobis distance of a position measurement z with noise
  // covariance r from the current prediction, and the innovation covariance
  // S = P_pos + r it was measured with.
  struct Innovation {
    Vec2 residual = Vec2::Zero();
    Mat2 s = Mat2::Identity();
    double mahalanobis2 = 0;
    double log_det_s = 0;
  };
  Innovation innovation(const Vec2& z, const Mat2& r) const;

  // The measurement update (Joseph form, so P stays symmetric positive).
  void update(const Vec2& z, const Mat2& r);

  const Vec4& state() const { return x_; }
  const Mat4& covariance() const { return p_; }
  Vec2 position() const { return x_.head<2>(); }
  Vec2 velocity() const { return x_.tail<2>(); }
  Mat2 position_covariance() const { return p_.topLeftCorner<2, 2>(); }

 private:
  Vec4 x_;
  Mat4 p_;
};

}  // namespace pomnet::track
