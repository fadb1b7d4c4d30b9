#include "pomnet/edge_camera/pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

#include "pomnet/rle.hpp"

namespace pomnet::edge_camera {
namespace {

cv::Mat kernel(int size) {
  return size > 0 ? cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(size, size)) : cv::Mat();
}

std::string size_text(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

}  // namespace

std::string_view to_string(FrameError e) {
  switch (e) {
    case FrameError::kNone: return "none";
    case FrameError::kCorrupt: return "corrupt_frame";
    case FrameError::kWrongSize: return "wrong_size";
    case FrameError::kDetector: return "detector_failed";
  }
  return "none";
}

Result<Pipeline> Pipeline::create(const geometry::CameraModel& camera, const PipelineOptions& options,
                                  std::unique_ptr<PeopleDetector> detector) {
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
  if (uses_background(options.front_end)) p.background_ = BackgroundModel(processing, options);
  if (uses_detector(options.front_end)) {
    if (detector) {
      p.detector_ = std::move(detector);
    } else {
      auto made = make_detector(options);
      if (!made) return made.status();
      p.detector_ = std::move(made).value();
    }
    const cv::Size detect(std::max(1, static_cast<int>(std::lround(p.image_size_.width * options.detect_scale))),
                          std::max(1, static_cast<int>(std::lround(p.image_size_.height * options.detect_scale))));
    p.detect_on_processing_ = detect == processing;
    if (!p.detect_on_processing_) p.detect_mapper_ = geometry::ViewMapper(camera, detect, options.undistort);
    p.boxes_mask_ = cv::Mat::zeros(p.view_size_, CV_8UC1);
  }
  p.open_kernel_ = kernel(options.open_size);
  p.close_kernel_ = kernel(options.close_size);
  return p;
}

void Pipeline::clean_up() {
  if (!open_kernel_.empty()) cv::morphologyEx(mask_, mask_, cv::MORPH_OPEN, open_kernel_);
  if (!close_kernel_.empty()) cv::morphologyEx(mask_, mask_, cv::MORPH_CLOSE, close_kernel_);
  if (options_.min_blob_area <= 0) return;
  const double scale = static_cast<double>(processing_size().area()) / view_size_.area();
  const int min_area = static_cast<int>(std::lround(options_.min_blob_area * scale));
  const int n = cv::connectedComponentsWithStats(mask_, labels_, stats_, centroids_, 8, CV_32S);
  std::vector<std::uint8_t> keep(static_cast<std::size_t>(n), 0);
  bool any_small = false;
  for (int i = 1; i < n; ++i) {
    keep[static_cast<std::size_t>(i)] = stats_.at<int>(i, cv::CC_STAT_AREA) >= min_area ? 255 : 0;
    any_small = any_small || keep[static_cast<std::size_t>(i)] == 0;
  }
  if (!any_small) return;
  for (int y = 0; y < mask_.rows; ++y) {
    const int* label = labels_.ptr<int>(y);
    std::uint8_t* m = mask_.ptr<std::uint8_t>(y);
    for (int x = 0; x < mask_.cols; ++x) m[x] = keep[static_cast<std::size_t>(label[x])];
  }
}

Status Pipeline::detect(const cv::Mat& bgr) {
  const cv::Mat* image = &small_;
  if (!detect_on_processing_) {
    detect_mapper_.to_processing(bgr, detect_scratch_, detect_image_);
    image = &detect_image_;
  }
  auto boxes = detector_->detect(*image);
  if (!boxes) return boxes.status();
  draw_boxes(*boxes, image->size(), options_.box_margin, boxes_mask_);
  const float sx = static_cast<float>(view_size_.width) / static_cast<float>(image->cols);
  const float sy = static_cast<float>(view_size_.height) / static_cast<float>(image->rows);
  view_boxes_.clear();
  for (const PersonBox& b : *boxes) {
    view_boxes_.push_back({cv::Rect2f(b.box.x * sx, b.box.y * sy, b.box.width * sx, b.box.height * sy), b.score});
  }
  return Status::ok_status();
}

PipelineResult Pipeline::process(const cv::Mat& frame) {
  const double t_s = static_cast<double>(processed_) / options_.fps;
  return process(frame, static_cast<TimeNs>(std::llround(t_s * 1e9)));
}

PipelineResult Pipeline::process(const cv::Mat& frame, TimeNs capture_time_ns) {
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
  const double t_s = ns_to_seconds(capture_time_ns);
  const std::uint64_t index = processed_++;
  const bool subtract = uses_background(options_.front_end);
  if (subtract) {
    const Classification c = background_.classify(small_, t_s, mask_);
    result.gain = c.gain;
    result.lighting_change = c.lighting_change;
    if (c.phase != BackgroundPhase::kRunning) {
      result.warm = false;
      result.relearning = c.phase == BackgroundPhase::kRelearn;
      return result;
    }
    clean_up();
    background_.update(mask_, t_s);
    mapper_.processing_to_view(mask_, view_);
  }
  if (detector_) {
    if (index % static_cast<std::uint64_t>(options_.detect_every) == 0) {
      if (Status s = detect(*bgr); !s) {
        result.error = FrameError::kDetector;
        result.detail = s.message;
        return result;
      }
    }
    result.people_boxes = view_boxes_.size();
    if (subtract) {
      cv::bitwise_and(view_, boxes_mask_, view_);
    } else {
      view_ = boxes_mask_;
    }
  }
  result.warm = true;
  result.view_mask = view_;
  result.foreground_pixels = cv::countNonZero(view_);
  result.rle = rle::encode_mask(view_.ptr<std::uint8_t>(), view_.cols, view_.rows,
                                static_cast<std::ptrdiff_t>(view_.step[0]));
  return result;
}

}  // namespace pomnet::edge_camera
