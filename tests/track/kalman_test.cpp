#include "pomnet/track/kalman.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <random>

namespace pomnet::track {
namespace {

TEST(ConstantVelocityKalman, LearnsTheVelocityOfAWalker) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.1);
  ConstantVelocityKalman kf(1.0, 2.0, 0.01, 1.0);
  const double dt = 0.04;
  const Mat2 r = Mat2::Identity() * 0.01;
  for (int k = 1; k <= 100; ++k) {
    kf.predict(dt, 1.0);
    const double t = k * dt;
    kf.update(Vec2(1.0 + 1.2 * t + noise(rng), 2.0 - 0.5 * t + noise(rng)), r);
  }
  EXPECT_NEAR(kf.velocity().x(), 1.2, 0.15);
  EXPECT_NEAR(kf.velocity().y(), -0.5, 0.15);
  EXPECT_NEAR(kf.position().x(), 1.0 + 1.2 * 4.0, 0.1);
  // The covariance stays symmetric positive definite.
  const Mat4& p = kf.covariance();
  EXPECT_LT((p - p.transpose()).norm(), 1e-12);
  EXPECT_GT(p.determinant(), 0.0);
}

TEST(ConstantVelocityKalman, PredictionWidensAndLooksBackward) {
  ConstantVelocityKalman kf(0, 0, 0.01, 0.25);
  kf.update(Vec2(0, 0), Mat2::Identity() * 0.01);
  const double before = kf.position_covariance()(0, 0);
  kf.predict(1.0, 1.0);
  EXPECT_GT(kf.position_covariance()(0, 0), before + 0.3);  // q/3 + vel var
  const Gaussian2 back = kf.position_at(-0.5, 1.0);
  EXPECT_GT(back.cov.determinant(), 0.0);
  const auto in = kf.innovation(Vec2(1, 0), Mat2::Identity() * 0.01);
  EXPECT_NEAR(in.mahalanobis2, 1.0 / in.s(0, 0), 1e-12);
  kf.predict(-1.0, 1.0);  // ignored
  EXPECT_DOUBLE_EQ(kf.position().x(), 0.0);
}

}  // namespace
}  // namespace pomnet::track
