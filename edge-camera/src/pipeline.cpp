#include "pomnet/edge_camera/pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "pomnet/rle.hpp"

namespace pomnet::edge_camera {
namespace {

cv::Mat kernel(int size) {
  return size > 0 ? cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(size, size)) : cv::Mat();
}

std::string size_text(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

}  // namespace

std::string_view to_string(Subtractor s) { return s == Subtractor::kMog2 ? "mog2" : "knn"; }

std::string_view to_string(ProcessingSize s) {
  switch (s) {
    case ProcessingSize::kFull: return "full";
    case ProcessingSize::kHalf: return "half";
    case ProcessingSize::kView: return "view";
  }
  return "view";
}

std::string_view to_string(FrameError e) {
  switch (e) {
    case FrameError::kNone: return "none";
    case FrameError::kCorrupt: return "corrupt_frame";
    case FrameError::kWrongSize: return "wrong_size";
  }
  return "none";
}

Result<Subtractor> parse_subtractor(std::string_view name) {
  if (name == "mog2") return Subtractor::kMog2;
  if (name == "knn") return Subtractor::kKnn;
  return Status::error("--subtractor: \"" + std::string(name) + "\" is not mog2 or knn");
}

Result<ProcessingSize> parse_processing_size(std::string_view name) {
  if (name == "full") return ProcessingSize::kFull;
  if (name == "half") return ProcessingSize::kHalf;
  if (name == "view") return ProcessingSize::kView;
  return Status::error("--process-size: \"" + std::string(name) + "\" is not full, half or view");
}

Status validate(const PipelineOptions& o) {
  if (o.history < 1) return Status::error("--history: must be >= 1, got " + std::to_string(o.history));
  if (o.learning_rate > 1) return Status::error("--learning-rate: must be <= 1 (negative = automatic)");
  if (o.warmup_frames < 0) return Status::error("--warmup: must be >= 0");
  if (o.open_size < 0 || o.open_size > 31) return Status::error("--open: kernel size must be 0..31");
  if (o.close_size < 0 || o.close_size > 31) return Status::error("--close: kernel size must be 0..31");
  if (o.min_blob_area < 0) return Status::error("--min-blob-area: must be >= 0");
  if (!std::isfinite(o.threshold)) return Status::error("--threshold: must be a number");
  return Status::ok_status();
}

Result<Pipeline> Pipeline::create(const geometry::CameraModel& camera, const PipelineOptions& options) {
  if (Status s = validate(options); !s) return s;
  Pipeline p;
  p.options_ = options;
  p.image_size_ = cv::Size(camera.image_width(), camera.image_height());
  p.view_size_ = cv::Size(camera.view_width(), camera.view_height());
  if (p.image_size_.area() <= 0 || p.view_size_.area() <= 0) {
    return Status::error("camera \"" + camera.id() + "\": empty image or view size");
  }
  cv::Size processing = p.view_size_;
  switch (options.processing_size) {
    case ProcessingSize::kFull: processing = p.image_size_; break;
    case ProcessingSize::kHalf:
      processing = cv::Size((p.image_size_.width + 1) / 2, (p.image_size_.height + 1) / 2);
      break;
    case ProcessingSize::kView: break;
  }
  // Below full size the frame is shrunk first and undistorted at processing
  // size: 4x fewer pixels to remap at half size.
  p.mapper_ = geometry::ViewMapper(camera, processing, options.undistort);
  const double threshold = options.threshold;
  if (options.subtractor == Subtractor::kMog2) {
    p.subtractor_ = cv::createBackgroundSubtractorMOG2(options.history, threshold > 0 ? threshold : 16.0, true);
  } else {
    p.subtractor_ = cv::createBackgroundSubtractorKNN(options.history, threshold > 0 ? threshold : 400.0, true);
  }
  p.open_kernel_ = kernel(options.open_size);
  p.close_kernel_ = kernel(options.close_size);
  return p;
}

PipelineResult Pipeline::process(const cv::Mat& frame) {
  PipelineResult result;
  if (frame.empty() || frame.depth() != CV_8U ||
      (frame.channels() != 1 && frame.channels() != 3 && frame.channels() != 4)) {
    result.error = FrameError::kCorrupt;
    result.detail = frame.empty() ? "empty frame" : "not an 8-bit 1/3/4-channel image";
    return result;
  }
  if (frame.size() != image_size_) {
    result.error = FrameError::kWrongSize;
    result.detail = "frame is " + size_text(frame.size()) + ", camera image size is " + size_text(image_size_);
    return result;
  }
  const cv::Mat* bgr = &frame;
  if (frame.channels() == 1) {
    cv::cvtColor(frame, bgr_, cv::COLOR_GRAY2BGR);
    bgr = &bgr_;
  } else if (frame.channels() == 4) {
    cv::cvtColor(frame, bgr_, cv::COLOR_BGRA2BGR);
    bgr = &bgr_;
  }
  mapper_.to_processing(*bgr, undistorted_, small_);
  // Automatic rate: OpenCV's fast schedule while warming up, then 1/history,
  // so that a person who stays still fades into the background only after
  // about 0.1 * history frames (MOG2's background ratio 0.9).
  double rate = options_.learning_rate;
  if (rate < 0 && processed_ >= static_cast<std::uint64_t>(options_.warmup_frames)) {
    rate = 1.0 / options_.history;
  }
  subtractor_->apply(small_, foreground_, rate);
  ++processed_;
  if (processed_ <= static_cast<std::uint64_t>(options_.warmup_frames)) {
    result.warm = false;
    return result;
  }
  // Shadows are 127, foreground 255: keep only the latter.
  cv::threshold(foreground_, mask_, 200, 255, cv::THRESH_BINARY);
  if (!open_kernel_.empty()) cv::morphologyEx(mask_, mask_, cv::MORPH_OPEN, open_kernel_);
  if (!close_kernel_.empty()) cv::morphologyEx(mask_, mask_, cv::MORPH_CLOSE, close_kernel_);
  if (options_.min_blob_area > 0) {
    const double scale = static_cast<double>(processing_size().area()) / view_size_.area();
    const int min_area = static_cast<int>(std::lround(options_.min_blob_area * scale));
    const int n = cv::connectedComponentsWithStats(mask_, labels_, stats_, centroids_, 8, CV_32S);
    std::vector<std::uint8_t> keep(static_cast<std::size_t>(n), 0);
    bool any_small = false;
    for (int i = 1; i < n; ++i) {
      keep[static_cast<std::size_t>(i)] = stats_.at<int>(i, cv::CC_STAT_AREA) >= min_area ? 255 : 0;
      any_small = any_small || keep[static_cast<std::size_t>(i)] == 0;
    }
    if (any_small) {
      for (int y = 0; y < mask_.rows; ++y) {
        const int* label = labels_.ptr<int>(y);
        std::uint8_t* m = mask_.ptr<std::uint8_t>(y);
        for (int x = 0; x < mask_.cols; ++x) m[x] = keep[static_cast<std::size_t>(label[x])];
      }
    }
  }
  mapper_.processing_to_view(mask_, view_);
  result.warm = true;
  result.view_mask = view_;
  result.foreground_pixels = cv::countNonZero(view_);
  result.rle = rle::encode_mask(view_.ptr<std::uint8_t>(), view_.cols, view_.rows,
                                static_cast<std::ptrdiff_t>(view_.step[0]));
  return result;
}

}  // namespace pomnet::edge_camera
