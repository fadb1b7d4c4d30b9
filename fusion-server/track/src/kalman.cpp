#include "pomnet/track/kalman.hpp"

#include <Eigen/LU>
#include <cmath>

namespace pomnet::track {
namespace {

Mat4 transition(double dt) {
  Mat4 f = Mat4::Identity();
  f(0, 2) = dt;
  f(1, 3) = dt;
  return f;
}

Mat4 process_noise(double dt, double q) {
  const double a = q * dt * dt * dt / 3.0;
  const double b = q * dt * dt / 2.0;
  const double c = q * dt;
  Mat4 m = Mat4::Zero();
  m(0, 0) = a;
  m(1, 1) = a;
  m(0, 2) = b;
  m(2, 0) = b;
  m(1, 3) = b;
  m(3, 1) = b;
  m(2, 2) = c;
  m(3, 3) = c;
  return m;
}

}  // namespace

ConstantVelocityKalman::ConstantVelocityKalman(double x, double y, double pos_var, double vel_var) {
  x_ << x, y, 0.0, 0.0;
  p_ = Mat4::Zero();
  p_(0, 0) = pos_var;
  p_(1, 1) = pos_var;
  p_(2, 2) = vel_var;
  p_(3, 3) = vel_var;
}

void ConstantVelocityKalman::predict(double dt, double q) {
  if (!(dt > 0)) return;
  const Mat4 f = transition(dt);
  x_ = f * x_;
  p_ = f * p_ * f.transpose() + process_noise(dt, q);
}

Gaussian2 ConstantVelocityKalman::position_at(double dt, double q) const {
  Gaussian2 g;
  g.mean = x_.head<2>() + dt * x_.tail<2>();
  const Mat4 f = transition(dt);
  const Mat4 p = f * p_ * f.transpose() + process_noise(std::abs(dt), q);
  g.cov = p.topLeftCorner<2, 2>();
  return g;
}

ConstantVelocityKalman::Innovation ConstantVelocityKalman::innovation(const Vec2& z,
                                                                      const Mat2& r) const {
  Innovation in;
  in.residual = z - x_.head<2>();
  in.s = p_.topLeftCorner<2, 2>() + r;
  const double det = in.s.determinant();
  in.mahalanobis2 = in.residual.dot(in.s.inverse() * in.residual);
  in.log_det_s = std::log(det);
  return in;
}

void ConstantVelocityKalman::update(const Vec2& z, const Mat2& r) {
  // H = [I 0]: the gain and the Joseph form written with blocks.
  const Mat2 s = p_.topLeftCorner<2, 2>() + r;
  const Eigen::Matrix<double, 4, 2> k = p_.leftCols<2>() * s.inverse();
  x_ += k * (z - x_.head<2>());
  Mat4 i_kh = Mat4::Identity();
  i_kh.leftCols<2>() -= k;
  p_ = i_kh * p_ * i_kh.transpose() + k * r * k.transpose();
  p_ = 0.5 * (p_ + p_.transpose());
}

}  // namespace pomnet::track
