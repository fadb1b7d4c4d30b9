#include "pomnet/edge_camera/detector.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <string>

#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

namespace pomnet::edge_camera {
namespace {

std::string shape_text(const cv::Mat& m) {
  std::string s = "[";
  for (int i = 0; i < m.dims; ++i) s += (i ? ", " : "") + std::to_string(m.size[i]);
  return s + "]";
}

// The first line of an OpenCV exception's message.
std::string first_line(const std::exception& e) {
  std::string s = e.what();
  while (!s.empty() && (s.front() == '\n' || s.front() == ' ')) s.erase(s.begin());
  const auto nl = s.find('\n');
  return nl == std::string::npos ? s : s.substr(0, nl);
}

class HogDetector final : public PeopleDetector {
 public:
  explicit HogDetector(double threshold) : threshold_(threshold) {
    hog_.setSVMDetector(cv::HOGDescriptor::getDefaultPeopleDetector());
  }
  Result<std::vector<PersonBox>> detect(const cv::Mat& image) override {
    std::vector<PersonBox> out;
    if (image.cols < hog_.winSize.width || image.rows < hog_.winSize.height) return out;
    std::vector<cv::Rect> found;
    std::vector<double> weights;
    hog_.detectMultiScale(image, found, weights, 0, cv::Size(8, 8), cv::Size(), 1.05, 2.0, false);
    for (std::size_t i = 0; i < found.size(); ++i) {
      const double w = i < weights.size() ? weights[i] : 0;
      if (w >= threshold_) out.push_back({cv::Rect2f(found[i]), static_cast<float>(w)});
    }
    return out;
  }

 private:
  cv::HOGDescriptor hog_;
  double threshold_;
};

class DnnDetector final : public PeopleDetector {
 public:
  DnnDetector(cv::dnn::Net net, const PipelineOptions& o, std::string file)
      : net_(std::move(net)), input_(o.dnn_width, o.dnn_height), file_(std::move(file)) {
    decode_.layout = o.dnn_layout;
    decode_.person_class = o.dnn_class;
    decode_.threshold = static_cast<float>(o.dnn_threshold);
    decode_.nms = static_cast<float>(o.dnn_nms);
    decode_.input = input_;
  }
  Result<std::vector<PersonBox>> detect(const cv::Mat& image) override {
    const Letterbox lb = letterbox_for(image.size(), input_);
    canvas_.create(input_, CV_8UC3);
    canvas_.setTo(cv::Scalar(114, 114, 114));
    cv::resize(image, canvas_(cv::Rect(cv::Point(static_cast<int>(lb.offset.x), static_cast<int>(lb.offset.y)), lb.scaled)),
               lb.scaled, 0, 0, cv::INTER_LINEAR);
    cv::dnn::blobFromImage(canvas_, blob_, 1.0 / 255, input_, cv::Scalar(), true, false, CV_32F);
    cv::Mat output;
    try {
      net_.setInput(blob_);
      output = net_.forward();
    } catch (const std::exception& e) {
      return Status::error("--dnn-model " + file_ + ": forward pass failed: " + first_line(e));
    }
    auto boxes = decode_yolo(output, decode_);
    if (!boxes) return Status::error("--dnn-model " + file_ + ": " + boxes.error());
    for (PersonBox& b : *boxes) {
      b.box.x = static_cast<float>((b.box.x - lb.offset.x) / lb.scale);
      b.box.y = static_cast<float>((b.box.y - lb.offset.y) / lb.scale);
      b.box.width = static_cast<float>(b.box.width / lb.scale);
      b.box.height = static_cast<float>(b.box.height / lb.scale);
    }
    return boxes;
  }

 private:
  cv::dnn::Net net_;
  cv::Size input_;
  std::string file_;
  YoloDecodeOptions decode_;
  cv::Mat canvas_, blob_;
};

}  // namespace

std::unique_ptr<PeopleDetector> make_hog_detector(const PipelineOptions& options) {
  return std::make_unique<HogDetector>(options.hog_threshold);
}

Result<std::unique_ptr<PeopleDetector>> make_dnn_detector(const PipelineOptions& options) {
  const std::string& file = options.dnn_model;
  if (file.empty()) return Status::error("--front-end " + std::string(to_string(options.front_end)) +
                                         ": needs --dnn-model FILE.onnx");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    return Status::error("--dnn-model " + file + ": no such file");
  }
  cv::dnn::Net net;
  try {
    net = cv::dnn::readNetFromONNX(file);
  } catch (const std::exception& e) {
    return Status::error("--dnn-model " + file + ": cannot load as ONNX: " + first_line(e));
  }
  if (net.empty()) return Status::error("--dnn-model " + file + ": cannot load as ONNX: empty network");
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  auto detector = std::make_unique<DnnDetector>(std::move(net), options, file);
  // One try on a grey image: the output's shape must decode.
  auto tried = detector->detect(cv::Mat(options.dnn_height, options.dnn_width, CV_8UC3, cv::Scalar(114, 114, 114)));
  if (!tried) return tried.status();
  return std::unique_ptr<PeopleDetector>(std::move(detector));
}

Result<std::unique_ptr<PeopleDetector>> make_detector(const PipelineOptions& options) {
  switch (options.front_end) {
    case FrontEnd::kHog:
    case FrontEnd::kHogBgsub: return make_hog_detector(options);
    case FrontEnd::kDnn:
    case FrontEnd::kDnnBgsub: return make_dnn_detector(options);
    case FrontEnd::kBgsub: break;
  }
  return Status::error("--front-end bgsub: no detector");
}

Result<std::vector<PersonBox>> decode_yolo(const cv::Mat& output, const YoloDecodeOptions& o) {
  if (output.empty() || output.depth() != CV_32F) {
    return Status::error("network output " + shape_text(output) + " is not a float tensor");
  }
  // The tensor as a 2-d matrix, one row per candidate.
  cv::Mat rows;
  DnnLayout layout = o.layout;
  if (output.dims == 2) {
    rows = output;
    if (layout == DnnLayout::kAuto) layout = DnnLayout::kYoloV5;
    if (layout == DnnLayout::kYoloV8) rows = output.t();
  } else if (output.dims == 3 && output.size[0] == 1) {
    const cv::Mat m(output.size[1], output.size[2], CV_32F, const_cast<void*>(static_cast<const void*>(output.ptr<float>())));
    if (layout == DnnLayout::kAuto) layout = output.size[1] < output.size[2] ? DnnLayout::kYoloV8 : DnnLayout::kYoloV5;
    rows = layout == DnnLayout::kYoloV8 ? cv::Mat(m.t()) : m;
  } else {
    return Status::error("network output " + shape_text(output) +
                         " is not [1, N, 5 + classes], [N, 5 + classes] or [1, 4 + classes, N]");
  }
  const int first_class = layout == DnnLayout::kYoloV5 ? 5 : 4;
  const int column = first_class + o.person_class;
  if (o.person_class < 0 || rows.cols <= column) {
    return Status::error("network output " + shape_text(output) + " read as " +
                         (layout == DnnLayout::kYoloV5 ? "yolov5" : "yolov8") + " has " +
                         std::to_string(std::max(0, rows.cols - first_class)) + " classes, no class " +
                         std::to_string(o.person_class));
  }
  // Boxes in 0..1: scaled to the input size.
  float max_coord = 0;
  for (int i = 0; i < rows.rows; ++i) {
    const float* r = rows.ptr<float>(i);
    max_coord = std::max({max_coord, r[0], r[1], r[2], r[3]});
  }
  const bool normalised = max_coord <= 1.5f;
  const float sx = normalised ? static_cast<float>(o.input.width) : 1.f;
  const float sy = normalised ? static_cast<float>(o.input.height) : 1.f;
  std::vector<cv::Rect2d> boxes;
  std::vector<float> scores;
  for (int i = 0; i < rows.rows; ++i) {
    const float* r = rows.ptr<float>(i);
    const float score = layout == DnnLayout::kYoloV5 ? r[4] * r[column] : r[column];
    if (!(score >= o.threshold)) continue;
    const float w = r[2] * sx, h = r[3] * sy;
    if (!(w > 0 && h > 0)) continue;
    boxes.emplace_back(r[0] * sx - w / 2, r[1] * sy - h / 2, w, h);
    scores.push_back(score);
  }
  std::vector<int> keep;
  cv::dnn::NMSBoxes(boxes, scores, o.threshold, o.nms, keep);
  std::vector<PersonBox> out;
  out.reserve(keep.size());
  for (int k : keep) {
    const cv::Rect2d& b = boxes[static_cast<std::size_t>(k)];
    out.push_back({cv::Rect2f(static_cast<float>(b.x), static_cast<float>(b.y), static_cast<float>(b.width),
                              static_cast<float>(b.height)),
                   scores[static_cast<std::size_t>(k)]});
  }
  std::sort(out.begin(), out.end(), [](const PersonBox& a, const PersonBox& b) { return a.score > b.score; });
  return out;
}

Letterbox letterbox_for(cv::Size image, cv::Size input) {
  Letterbox lb;
  lb.scale = std::min(static_cast<double>(input.width) / image.width, static_cast<double>(input.height) / image.height);
  lb.scaled = cv::Size(std::max(1, static_cast<int>(std::lround(image.width * lb.scale))),
                       std::max(1, static_cast<int>(std::lround(image.height * lb.scale))));
  lb.scaled.width = std::min(lb.scaled.width, input.width);
  lb.scaled.height = std::min(lb.scaled.height, input.height);
  lb.offset = cv::Point2d((input.width - lb.scaled.width) / 2, (input.height - lb.scaled.height) / 2);
  return lb;
}

void draw_boxes(const std::vector<PersonBox>& boxes, cv::Size from, double margin, cv::Mat& mask) {
  CV_Assert(mask.type() == CV_8UC1 && !mask.empty());
  mask.setTo(cv::Scalar(0));
  const double sx = static_cast<double>(mask.cols) / from.width, sy = static_cast<double>(mask.rows) / from.height;
  for (const PersonBox& b : boxes) {
    const double mx = margin * b.box.width, my = margin * b.box.height;
    // Pixel edges scale as x' = x s (cv::resize maps pixel centres
    // x + 0.5 to (x + 0.5) s: the same for edges).
    const int x0 = static_cast<int>(std::floor((b.box.x - mx) * sx));
    const int y0 = static_cast<int>(std::floor((b.box.y - my) * sy));
    const int x1 = static_cast<int>(std::ceil((b.box.x + b.box.width + mx) * sx));
    const int y1 = static_cast<int>(std::ceil((b.box.y + b.box.height + my) * sy));
    const cv::Rect r = cv::Rect(x0, y0, x1 - x0, y1 - y0) & cv::Rect(0, 0, mask.cols, mask.rows);
    if (r.area() > 0) mask(r).setTo(cv::Scalar(255));
  }
}

}  // namespace pomnet::edge_camera
