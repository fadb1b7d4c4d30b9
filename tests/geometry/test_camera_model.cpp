#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "pomnet/geometry/camera_model.hpp"

namespace pomnet::geometry {
namespace {

Eigen::Matrix3d intrinsics(double f, double cx, double cy) {
  Eigen::Matrix3d K;
  K << f, 0, cx, 0, f, cy, 0, 0, 1;
  return K;
}

// A camera at (0, 0, 2) looking along +x, level: camera x = -y room,
// camera y = -z room, camera z = +x room.
CameraModel level_camera(std::vector<double> distortion = {}) {
  auto pose = pose_from_look_at({0, 0, 2}, {1, 0, 2});
  EXPECT_TRUE(pose.ok());
  auto cam = CameraModel::from_matrices(intrinsics(500, 320, 240), std::move(distortion), *pose, 640, 480);
  EXPECT_TRUE(cam.ok()) << cam.error();
  return *cam;
}

TEST(Pose, LookAtFollowsOpenCvAxes) {
  auto pose = pose_from_look_at({0, 0, 2}, {1, 0, 2});
  ASSERT_TRUE(pose.ok());
  Eigen::Matrix3d expected;
  expected << 0, -1, 0,  //
      0, 0, -1,          //
      1, 0, 0;
  EXPECT_TRUE(pose->R.isApprox(expected, 1e-12)) << pose->R;
  EXPECT_TRUE(pose->t.isApprox(Eigen::Vector3d(0, 2, 0), 1e-12)) << pose->t.transpose();
}

TEST(Pose, LookAtRejectsDegenerateInput) {
  EXPECT_FALSE(pose_from_look_at({1, 1, 1}, {1, 1, 1}).ok());
  auto down = pose_from_look_at({1, 1, 3}, {1, 1, 0});  // up = +z parallel to the view
  ASSERT_FALSE(down.ok());
  EXPECT_NE(down.error().find("parallel"), std::string::npos) << down.error();
  EXPECT_TRUE(pose_from_look_at({1, 1, 3}, {1, 1, 0}, {0, 1, 0}).ok());
  EXPECT_FALSE(pose_from_look_at({0, 0, 0}, {1, 0, 0}, {0, 0, 0}).ok());
}

TEST(Pose, RvecTvecMatchesOpenCvRodrigues) {
  const Eigen::Vector3d rvec(0.3, -1.1, 0.7), tvec(0.5, -0.2, 3.0);
  const Pose pose = pose_from_rvec_tvec(rvec, tvec);
  cv::Mat R;
  cv::Rodrigues(cv::Mat(cv::Vec3d(rvec.x(), rvec.y(), rvec.z())), R);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(pose.R(r, c), R.at<double>(r, c), 1e-12);
  EXPECT_TRUE(pose_from_rvec_tvec(Eigen::Vector3d::Zero(), tvec).R.isIdentity());
}

TEST(CameraModel, LevelCameraProjectsByHand) {
  const CameraModel cam = level_camera();
  EXPECT_TRUE(cam.centre().isApprox(Eigen::Vector3d(0, 0, 2), 1e-12));
  // On the optical axis: the principal point.
  auto p = cam.project({5, 0, 2});
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->x(), 320, 1e-9);
  EXPECT_NEAR(p->y(), 240, 1e-9);
  // 1 m to the right (-y room) at 5 m, 1 m lower: +100 px each.
  p = cam.project({5, -1, 1});
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->x(), 420, 1e-9);
  EXPECT_NEAR(p->y(), 340, 1e-9);
  EXPECT_FALSE(cam.project({-1, 0, 2}).has_value());  // behind
  EXPECT_FALSE(cam.project({0, 3, 2}).has_value());   // in the camera plane
  EXPECT_FALSE(cam.project_undistorted({-5, 0, 0}).has_value());
}

struct DistortionCase {
  const char* name;
  std::vector<double> coefficients;
};

class Distortion : public ::testing::TestWithParam<DistortionCase> {};

// project() must agree with cv::projectPoints, for every coefficient count.
TEST_P(Distortion, ProjectMatchesOpenCv) {
  Eigen::Matrix3d K = intrinsics(480, 330, 235);
  K(1, 1) = 490;
  auto pose = pose_from_look_at({0.1, 0.2, 2.1}, {3.5, 3.4, 0.9});
  ASSERT_TRUE(pose.ok());
  auto cam = CameraModel::from_matrices(K, GetParam().coefficients, *pose, 640, 480);
  ASSERT_TRUE(cam.ok()) << cam.error();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(0.5, 7.0), uy(0.5, 6.9), uz(0.0, 2.0);
  std::vector<cv::Point3d> world;
  while (world.size() < 200) {
    const Eigen::Vector3d w(ux(rng), uy(rng), uz(rng));
    const auto u = cam->project_undistorted(w);
    // Inside the image, where the calibrated model is meant to hold.
    if (u && u->x() > 0 && u->x() < 640 && u->y() > 0 && u->y() < 480) world.emplace_back(w.x(), w.y(), w.z());
  }
  std::vector<cv::Point2d> expected;
  cv::projectPoints(world, cam->rvec_cv(), cam->tvec_cv(), cam->camera_matrix_cv(), cam->distortion_cv(), expected);
  cv::Mat dist_exact(1, static_cast<int>(GetParam().coefficients.size()), CV_64F);
  for (std::size_t i = 0; i < GetParam().coefficients.size(); ++i)
    dist_exact.at<double>(0, static_cast<int>(i)) = GetParam().coefficients[i];
  std::vector<cv::Point2d> expected_exact;
  cv::projectPoints(world, cam->rvec_cv(), cam->tvec_cv(), cam->camera_matrix_cv(), dist_exact, expected_exact);
  for (std::size_t i = 0; i < world.size(); ++i) {
    const auto p = cam->project({world[i].x, world[i].y, world[i].z});
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR(p->x(), expected[i].x, 1e-6);
    EXPECT_NEAR(p->y(), expected[i].y, 1e-6);
    EXPECT_NEAR(p->x(), expected_exact[i].x, 1e-6);  // padding to 14 changes nothing
    EXPECT_NEAR(p->y(), expected_exact[i].y, 1e-6);
  }
}

// undistort_pixel(project(p)) == project_undistorted(p).
TEST_P(Distortion, UndistortInvertsProject) {
  auto pose = pose_from_look_at({0.1, 0.2, 2.1}, {3.5, 3.4, 0.9});
  ASSERT_TRUE(pose.ok());
  auto cam = CameraModel::from_matrices(intrinsics(500, 319.5, 239.5), GetParam().coefficients, *pose, 640, 480);
  ASSERT_TRUE(cam.ok()) << cam.error();
  int checked = 0;
  for (double x = 0.5; x < 7; x += 0.5)
    for (double y = 0.5; y < 7; y += 0.5)
      for (double z : {0.0, 1.0, 1.8}) {
        const auto u = cam->project_undistorted({x, y, z});
        if (!u || u->x() < 20 || u->x() > 620 || u->y() < 20 || u->y() > 460) continue;
        const auto d = cam->project({x, y, z});
        ASSERT_TRUE(d.has_value());
        const Eigen::Vector2d back = cam->undistort_pixel(*d);
        EXPECT_NEAR(back.x(), u->x(), 1e-3) << x << " " << y << " " << z;
        EXPECT_NEAR(back.y(), u->y(), 1e-3) << x << " " << y << " " << z;
        ++checked;
      }
  EXPECT_GT(checked, 50);
}

INSTANTIATE_TEST_SUITE_P(
    Coefficients, Distortion,
    ::testing::Values(DistortionCase{"none", {}}, DistortionCase{"k4", {-0.25, 0.08, 0.001, -0.0005}},
                      DistortionCase{"k5", {-0.25, 0.08, 0.001, -0.0005, -0.01}},
                      DistortionCase{"rational8", {-0.2, 0.05, 0.001, -0.0005, 0.01, 0.02, -0.01, 0.005}},
                      DistortionCase{"prism12", {-0.2, 0.05, 0.001, -0.0005, 0.01, 0.02, -0.01, 0.005, 0.001,
                                                 -0.0002, 0.0005, 0.0001}},
                      DistortionCase{"tilt14", {-0.2, 0.05, 0.001, -0.0005, 0.01, 0.02, -0.01, 0.005, 0.001,
                                                -0.0002, 0.0005, 0.0001, 0.01, -0.02}}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(CameraModel, ViewScalingFollowsResizeConvention) {
  auto pose = pose_from_look_at({0, 0, 2}, {1, 0, 2});
  auto cam = CameraModel::from_matrices(intrinsics(500, 320, 240), {}, *pose, 640, 480, 320, 240);
  ASSERT_TRUE(cam.ok());
  // Image edges map to view edges; pixel centres (2i, 2i+1) straddle view pixel i.
  EXPECT_TRUE(cam->to_view({-0.5, -0.5}).isApprox(Eigen::Vector2d(-0.5, -0.5)));
  EXPECT_TRUE(cam->to_view({639.5, 479.5}).isApprox(Eigen::Vector2d(319.5, 239.5)));
  EXPECT_TRUE(cam->to_view({0.5, 0.5}).isApprox(Eigen::Vector2d(0, 0)));
  const Eigen::Vector2d p(123.4, 56.7);
  EXPECT_TRUE(cam->from_view(cam->to_view(p)).isApprox(p, 1e-12));
  EXPECT_EQ(cam->view_width(), 320);
  EXPECT_EQ(cam->image_width(), 640);
}

TEST(CameraModel, BackprojectToFloorInvertsProjection) {
  auto pose = pose_from_look_at({0.1, 0.2, 2.1}, {3.5, 3.4, 0.9});
  auto cam = CameraModel::from_matrices(intrinsics(500, 319.5, 239.5), {}, *pose, 640, 480);
  ASSERT_TRUE(cam.ok());
  for (const Eigen::Vector3d& w : {Eigen::Vector3d(2, 3, 0), Eigen::Vector3d(6, 1, 0), Eigen::Vector3d(4, 4, 1.8)}) {
    const auto u = cam->project_undistorted(w);
    ASSERT_TRUE(u.has_value());
    const auto back = cam->backproject_to_plane(*u, w.z());
    ASSERT_TRUE(back.has_value());
    EXPECT_TRUE(back->isApprox(w, 1e-9)) << back->transpose();
  }
  // A pixel above the horizon never meets the floor.
  EXPECT_FALSE(cam->backproject_to_plane({320, -2000}, 0.0).has_value());
}

TEST(CameraModel, FromMatricesRejectsImpossibleCameras) {
  auto pose = pose_from_look_at({0, 0, 2}, {1, 0, 2});
  const auto K = intrinsics(500, 320, 240);
  EXPECT_FALSE(CameraModel::from_matrices(K, {0.1, 0.2, 0.3}, *pose, 640, 480).ok());
  EXPECT_FALSE(CameraModel::from_matrices(K, {}, *pose, 640, 480, 800, 480).ok());
  EXPECT_FALSE(CameraModel::from_matrices(K, {}, *pose, 0, 480).ok());
  EXPECT_FALSE(CameraModel::from_matrices(intrinsics(-500, 320, 240), {}, *pose, 640, 480).ok());
  EXPECT_FALSE(CameraModel::from_matrices(K, {std::nan(""), 0, 0, 0}, *pose, 640, 480).ok());
}

TEST(CameraModel, FromConfigReadsEitherPoseForm) {
  config::Camera c;
  c.set_id("a");
  c.set_image_width(640);
  c.set_image_height(480);
  c.mutable_intrinsics()->set_fx(500);
  c.mutable_intrinsics()->set_fy(500);
  c.mutable_intrinsics()->set_cx(320);
  c.mutable_intrinsics()->set_cy(240);
  c.mutable_pose()->mutable_position()->set_z(2);
  c.mutable_pose()->mutable_look_at()->set_x(1);
  c.mutable_pose()->mutable_look_at()->set_z(2);
  auto a = CameraModel::from_config(c);
  ASSERT_TRUE(a.ok()) << a.error();
  EXPECT_EQ(a->id(), "a");
  EXPECT_EQ(a->view_width(), 640);
  // The same pose as rvec/tvec.
  config::Camera d = c;
  d.mutable_pose()->Clear();
  const cv::Mat r = a->rvec_cv(), t = a->tvec_cv();
  for (int i = 0; i < 3; ++i) {
    d.mutable_pose()->add_rvec(r.at<double>(i));
    d.mutable_pose()->add_tvec(t.at<double>(i));
  }
  auto b = CameraModel::from_config(d);
  ASSERT_TRUE(b.ok()) << b.error();
  EXPECT_TRUE(b->R().isApprox(a->R(), 1e-12));
  EXPECT_TRUE(b->t().isApprox(a->t(), 1e-12));
  // Both forms at once.
  d.mutable_pose()->mutable_position()->set_z(2);
  EXPECT_FALSE(CameraModel::from_config(d).ok());
}

}  // namespace
}  // namespace pomnet::geometry
