#include "pomnet/edge_camera/debug_writer.hpp"

#include <cstdio>
#include <stdexcept>
#include <system_error>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace pomnet::edge_camera {
namespace {

void make_dir(const std::filesystem::path& dir) {
  if (dir.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw std::runtime_error("cannot create debug folder \"" + dir.string() + "\": " +
                             (ec ? ec.message() : "not a directory"));
  }
}

std::string numbered(const char* stem, std::uint64_t n) {
  char name[64];
  std::snprintf(name, sizeof name, "%s_%06llu.png", stem, static_cast<unsigned long long>(n));
  return name;
}

}  // namespace

cv::Mat make_overlay(const cv::Mat& undistorted, const cv::Mat& view_mask) {
  cv::Mat base;
  if (undistorted.empty()) {
    base = cv::Mat::zeros(view_mask.size(), CV_8UC3);
  } else if (undistorted.size() != view_mask.size()) {
    cv::resize(undistorted, base, view_mask.size(), 0, 0, cv::INTER_AREA);
  } else {
    base = undistorted.clone();
  }
  if (base.channels() == 1) cv::cvtColor(base, base, cv::COLOR_GRAY2BGR);
  cv::Mat tinted = base.clone();
  tinted.setTo(cv::Scalar(0, 0, 255), view_mask);
  cv::addWeighted(base, 0.5, tinted, 0.5, 0, base);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(view_mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::drawContours(base, contours, -1, cv::Scalar(0, 255, 255), 1);
  return base;
}

DebugWriter::DebugWriter(DebugWriterOptions options) : options_(std::move(options)) {
  make_dir(options_.mask_dir);
  make_dir(options_.overlay_dir);
}

bool DebugWriter::publish(const SilhouetteFrame& frame) {
  bool ok = true;
  if (!options_.mask_dir.empty()) {
    ok = cv::imwrite((options_.mask_dir / numbered("mask", frame.frame_number)).string(), frame.view_mask) && ok;
  }
  if (!options_.overlay_dir.empty()) {
    overlay_ = make_overlay(frame.undistorted, frame.view_mask);
    ok = cv::imwrite((options_.overlay_dir / numbered("overlay", frame.frame_number)).string(), overlay_) && ok;
  }
  if (ok) ++written_;
  return ok;
}

}  // namespace pomnet::edge_camera
