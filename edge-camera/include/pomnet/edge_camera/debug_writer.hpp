#pragma once
// Debugging view: writes each published silhouette to files, as
//   <dir>/mask_<frame>.png     the view-size mask, 0/255
//   <dir>/overlay_<frame>.png  the undistorted frame at view size, foreground
//                              tinted red, blob outlines in yellow
// (<frame> is the frame number, 6 digits). Pure: OpenCV only.

#include <filesystem>
#include <string>

#include "pomnet/edge_camera/runner.hpp"

namespace pomnet::edge_camera {

struct DebugWriterOptions {
  std::filesystem::path mask_dir;     // empty: no masks
  std::filesystem::path overlay_dir;  // empty: no overlays
};

class DebugWriter final : public FrameSink {
 public:
  // Creates the folders; throws std::runtime_error naming one it cannot make.
  explicit DebugWriter(DebugWriterOptions options);
  bool publish(const SilhouetteFrame& frame) override;
  std::uint64_t written() const { return written_; }

 private:
  DebugWriterOptions options_;
  cv::Mat overlay_, small_;
  std::uint64_t written_ = 0;
};

// The overlay image itself (BGR, view size), for tests and tools.
cv::Mat make_overlay(const cv::Mat& undistorted, const cv::Mat& view_mask);

}  // namespace pomnet::edge_camera
