#pragma once
// Shared helpers of the edge-camera tests: a synthetic scene (textured
// background, moving bright box) and camera models.

#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <random>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "pomnet/geometry/camera_model.hpp"

namespace pomnet::edge_camera::testing {

inline geometry::CameraModel camera(int w, int h, int view_w, int view_h, std::vector<double> distortion = {}) {
  Eigen::Matrix3d K;
  K << 500, 0, (w - 1) / 2.0, 0, 500, (h - 1) / 2.0, 0, 0, 1;
  auto c = geometry::CameraModel::from_matrices(K, std::move(distortion), geometry::Pose{}, w, h, view_w, view_h,
                                                "cam0");
  if (!c) throw std::runtime_error(c.error());
  return *c;
}

// A fixed textured background, with sensor noise per frame.
class Scene {
 public:
  Scene(int w, int h, unsigned seed = 1) : rng_(seed) {
    background_.create(h, w, CV_8UC3);
    cv::RNG r(seed);
    cv::Mat small(h / 8 + 1, w / 8 + 1, CV_8UC3);
    r.fill(small, cv::RNG::UNIFORM, 40, 200);
    cv::resize(small, background_, background_.size(), 0, 0, cv::INTER_LINEAR);
  }
  // The box (x, y, w, h) in full-image pixels drawn in a colour far from the
  // background; noise sigma 2.
  cv::Mat frame(const cv::Rect& box, int frame_index) {
    cv::Mat f = background_.clone();
    if (box.area() > 0) cv::rectangle(f, box, cv::Scalar(250, 20, 240), cv::FILLED);
    cv::Mat noise(f.size(), CV_16SC3);
    cv::RNG r(static_cast<std::uint64_t>(frame_index) + 1000);
    r.fill(noise, cv::RNG::NORMAL, 0, 2);
    cv::Mat out;
    f.convertTo(out, CV_16SC3);
    out += noise;
    out.convertTo(f, CV_8UC3);
    return f;
  }
  const cv::Mat& background() const { return background_; }

 private:
  cv::Mat background_;
  std::mt19937 rng_;
};

inline double iou(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat ab, aob;
  cv::bitwise_and(a != 0, b != 0, ab);
  cv::bitwise_or(a != 0, b != 0, aob);
  const int u = cv::countNonZero(aob);
  return u == 0 ? 1.0 : static_cast<double>(cv::countNonZero(ab)) / u;
}

inline std::filesystem::path temp_dir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("pomnet_edge_camera_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace pomnet::edge_camera::testing
