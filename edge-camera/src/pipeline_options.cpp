#include "pomnet/edge_camera/pipeline_options.hpp"

#include <cmath>
#include <string>

namespace pomnet::edge_camera {

std::string_view to_string(Subtractor s) { return s == Subtractor::kMog2 ? "mog2" : "knn"; }

std::string_view to_string(ProcessingSize s) {
  switch (s) {
    case ProcessingSize::kFull: return "full";
    case ProcessingSize::kHalf: return "half";
    case ProcessingSize::kView: return "view";
  }
  return "view";
}

std::string_view to_string(FrontEnd f) {
  switch (f) {
    case FrontEnd::kBgsub: return "bgsub";
    case FrontEnd::kHog: return "hog";
    case FrontEnd::kDnn: return "dnn";
    case FrontEnd::kHogBgsub: return "hog+bgsub";
    case FrontEnd::kDnnBgsub: return "dnn+bgsub";
  }
  return "bgsub";
}

std::string_view to_string(DnnLayout l) {
  switch (l) {
    case DnnLayout::kAuto: return "auto";
    case DnnLayout::kYoloV5: return "yolov5";
    case DnnLayout::kYoloV8: return "yolov8";
  }
  return "auto";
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

Result<FrontEnd> parse_front_end(std::string_view name) {
  for (FrontEnd f : {FrontEnd::kBgsub, FrontEnd::kHog, FrontEnd::kDnn, FrontEnd::kHogBgsub, FrontEnd::kDnnBgsub}) {
    if (name == to_string(f)) return f;
  }
  return Status::error("--front-end: \"" + std::string(name) + "\" is not bgsub, hog, dnn, hog+bgsub or dnn+bgsub");
}

Result<DnnLayout> parse_dnn_layout(std::string_view name) {
  for (DnnLayout l : {DnnLayout::kAuto, DnnLayout::kYoloV5, DnnLayout::kYoloV8}) {
    if (name == to_string(l)) return l;
  }
  return Status::error("--dnn-layout: \"" + std::string(name) + "\" is not auto, yolov5 or yolov8");
}

bool uses_background(FrontEnd f) {
  return f == FrontEnd::kBgsub || f == FrontEnd::kHogBgsub || f == FrontEnd::kDnnBgsub;
}

bool uses_detector(FrontEnd f) { return f != FrontEnd::kBgsub; }

Status validate(const PipelineOptions& o) {
  auto finite = [](double v) { return std::isfinite(v); };
  if (o.history < 1) return Status::error("--history: must be >= 1, got " + std::to_string(o.history));
  if (o.learning_rate > 1) return Status::error("--learning-rate: must be <= 1 (negative = automatic)");
  if (o.warmup_frames < 0) return Status::error("--warmup: must be >= 0");
  if (o.open_size < 0 || o.open_size > 31) return Status::error("--open: kernel size must be 0..31");
  if (o.close_size < 0 || o.close_size > 31) return Status::error("--close: kernel size must be 0..31");
  if (o.min_blob_area < 0) return Status::error("--min-blob-area: must be >= 0");
  if (!finite(o.threshold)) return Status::error("--threshold: must be a number");
  if (!finite(o.shadow_ratio_min) || o.shadow_ratio_min < 0 || o.shadow_ratio_min >= 1) {
    return Status::error("--shadow-ratio: the lower bound must be in [0, 1)");
  }
  if (!finite(o.shadow_ratio_max) ||
      (o.shadow_ratio_max != 0 && (o.shadow_ratio_max <= o.shadow_ratio_min || o.shadow_ratio_max > 1))) {
    return Status::error("--shadow-ratio: the upper bound must be 0 (off) or in (lower bound, 1]");
  }
  if (!finite(o.shadow_chroma) || o.shadow_chroma < 0 || o.shadow_chroma > 1) {
    return Status::error("--shadow-chroma: must be in [0, 1]");
  }
  if (!finite(o.still_seconds)) return Status::error("--still-seconds: must be a number");
  if (!finite(o.lighting_share) || o.lighting_share < 0 || o.lighting_share > 1) {
    return Status::error("--lighting-share: must be in [0, 1] (0 = off)");
  }
  if (!finite(o.lighting_gain) || o.lighting_gain < 0) return Status::error("--lighting-gain: must be >= 0 (0 = off)");
  if (!finite(o.relearn_seconds) || o.relearn_seconds < 0) return Status::error("--relearn-seconds: must be >= 0");
  if (!finite(o.fps) || o.fps <= 0) return Status::error("pipeline fps: must be > 0");
  if (!finite(o.detect_scale) || o.detect_scale < 0.1 || o.detect_scale > 4) {
    return Status::error("--detect-scale: must be in [0.1, 4]");
  }
  if (o.detect_every < 1) return Status::error("--detect-every: must be >= 1");
  if (!finite(o.box_margin) || o.box_margin < 0 || o.box_margin > 1) return Status::error("--box-margin: must be in [0, 1]");
  if (!finite(o.hog_threshold)) return Status::error("--hog-threshold: must be a number");
  if (o.dnn_width < 32 || o.dnn_width > 4096 || o.dnn_height < 32 || o.dnn_height > 4096) {
    return Status::error("--dnn-size: width and height must be 32..4096");
  }
  if (!finite(o.dnn_threshold) || o.dnn_threshold <= 0 || o.dnn_threshold > 1) {
    return Status::error("--dnn-threshold: must be in (0, 1]");
  }
  if (!finite(o.dnn_nms) || o.dnn_nms <= 0 || o.dnn_nms > 1) return Status::error("--dnn-nms: must be in (0, 1]");
  if (o.dnn_class < 0) return Status::error("--dnn-class: must be >= 0");
  if ((o.front_end == FrontEnd::kDnn || o.front_end == FrontEnd::kDnnBgsub) && o.dnn_model.empty()) {
    return Status::error("--front-end " + std::string(to_string(o.front_end)) + ": needs --dnn-model FILE.onnx");
  }
  return Status::ok_status();
}

}  // namespace pomnet::edge_camera
