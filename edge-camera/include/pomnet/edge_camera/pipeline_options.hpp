#pragma once
// The settings of the edge-camera pipeline (pipeline.hpp), its background
// model (background.hpp) and its people detectors (detector.hpp): one plain
// struct with defaults, and the parsers of its named values. Pure.

#include <string>
#include <string_view>

#include "pomnet/status.hpp"

namespace pomnet::edge_camera {

enum class Subtractor { kMog2, kKnn };
enum class ProcessingSize { kFull, kHalf, kView };
// Where the silhouette comes from: background subtraction, a people
// detector's boxes, or the subtraction restricted to the boxes (AND).
enum class FrontEnd { kBgsub, kHog, kDnn, kHogBgsub, kDnnBgsub };
// The output tensor of a YOLO-style ONNX detector:
//   kYoloV5: [1, N, 4 + 1 + C] or [N, 4 + 1 + C]: cx, cy, w, h, objectness,
//            C class scores (score = objectness * class score);
//   kYoloV8: [1, 4 + C, N]: cx, cy, w, h, C class scores (no objectness);
//   kAuto:   kYoloV8 when the tensor is 3-d with dims[1] < dims[2], else kYoloV5.
enum class DnnLayout { kAuto, kYoloV5, kYoloV8 };

std::string_view to_string(Subtractor s);
std::string_view to_string(ProcessingSize s);
std::string_view to_string(FrontEnd f);
std::string_view to_string(DnnLayout l);
Result<Subtractor> parse_subtractor(std::string_view name);          // "mog2", "knn"
Result<ProcessingSize> parse_processing_size(std::string_view name);  // "full", "half", "view"
Result<FrontEnd> parse_front_end(std::string_view name);  // "bgsub", "hog", "dnn", "hog+bgsub", "dnn+bgsub"
Result<DnnLayout> parse_dnn_layout(std::string_view name);  // "auto", "yolov5", "yolov8"
bool uses_background(FrontEnd f);  // bgsub, hog+bgsub, dnn+bgsub
bool uses_detector(FrontEnd f);    // every mode but bgsub

struct PipelineOptions {
  FrontEnd front_end = FrontEnd::kBgsub;

  // --- background subtraction -------------------------------------------
  Subtractor subtractor = Subtractor::kMog2;
  // Frames of background memory: the running learning rate is 1 / history.
  // 100 (4 s at 25 frames/s), not OpenCV's 500: with the selective update the
  // people are not learned whatever the rate, and a faster rate forgets the
  // people the warm-up saw sooner (on the simulator's 60 s demo, edge POM
  // MODA 90.6 % at 100 against 84.6 % at 500).
  int history = 100;
  // MOG2 varThreshold (squared Mahalanobis distance, OpenCV default 16) or KNN
  // dist2Threshold (OpenCV default 400); <= 0 takes that default.
  double threshold = 0;
  // Background model learning rate in [0, 1]; negative: automatic, OpenCV's
  // schedule (1 / min(2 n, history)) during warm-up, then 1 / history.
  double learning_rate = -1;
  int warmup_frames = 25;       // frames that only train the model
  bool undistort = true;        // false: the frames are already undistorted
  ProcessingSize processing_size = ProcessingSize::kView;
  int open_size = 3;            // opening kernel, processing pixels; 0 = none
  int close_size = 5;           // closing kernel, processing pixels; 0 = none
  int min_blob_area = 0;        // view pixels; 0 = keep every blob

  // Shadows. MOG2/KNN label a pixel shadow (dropped) when it is a darker
  // version of the background by a brightness ratio >= shadow_ratio_min
  // (their setShadowThreshold). Foreground pixels they miss (a soft shadow on
  // a textured surface) are shadow too when darker than the background image
  // by a ratio in [shadow_ratio_min, shadow_ratio_max] with a chromaticity
  // (b, g, r) / (b + g + r) within shadow_chroma of the background's (largest
  // of the three differences). shadow_ratio_max 0: no such second test.
  // 0.5 (OpenCV's own default) rather than 0.4: darker than half the
  // background, dark clothes on a grey floor are taken for shadow (the
  // simulator's demo, which has no person shadows: MODA 91.4 % at 0.5,
  // 90.7 % at 0.4, 92.9 % with no shadow detection at all).
  double shadow_ratio_min = 0.5;
  double shadow_ratio_max = 0.95;
  double shadow_chroma = 0.03;

  // Global gain compensation: each frame is divided by its brightness ratio
  // to the background image (over last frame's background pixels), so that
  // lighting drift and auto-exposure do not become foreground.
  bool gain_compensation = true;

  // Selective update: the model does not learn the foreground (dilated by
  // one pixel), so that people who stand still stay in the silhouette; a
  // pixel that has been foreground for still_seconds without a break is
  // learned again (a moved chair becomes background). <= 0: no selective
  // update, the model learns everything at the learning rate (as before).
  // MOG2 only: KNN always learns everything (see background.hpp).
  double still_seconds = 60;

  // Global lighting change (lights on/off, an exposure step): a frame whose
  // foreground (after shadows) covers more than lighting_share of the view,
  // or whose brightness ratio to the background leaves [1 / (1 + g), 1 + g]
  // (g = lighting_gain), restarts the model: relearned from that frame with
  // OpenCV's fast schedule for relearn_seconds, frames not published.
  // 0 turns either test off.
  double lighting_share = 0.4;
  double lighting_gain = 0.25;
  double relearn_seconds = 1.0;

  // Frame rate for the times of frames given without a capture time
  // (Pipeline::process(frame)); the time-based settings above use it.
  double fps = 25;

  // --- people detectors (front ends hog, dnn and their +bgsub) -----------
  // The detector sees the undistorted frame at detect_scale times the
  // captured image size (HOG finds people from about 100 px tall: upscale
  // for small people).
  double detect_scale = 1.0;
  int detect_every = 1;         // run the detector every N frames, boxes kept between
  double box_margin = 0.1;      // each box grown by this share of its size on every side
  double hog_threshold = 0.3;   // HOG: minimum SVM score of a kept box
  std::string dnn_model;        // DNN: the ONNX file (required for dnn front ends)
  int dnn_width = 640;          // DNN: network input size (letterboxed)
  int dnn_height = 640;
  double dnn_threshold = 0.4;   // DNN: minimum person score
  double dnn_nms = 0.45;        // DNN: non-maximum suppression IoU
  int dnn_class = 0;            // DNN: class index of "person" (COCO: 0)
  DnnLayout dnn_layout = DnnLayout::kAuto;
};
// One line naming the bad option, or ok.
Status validate(const PipelineOptions& options);

}  // namespace pomnet::edge_camera
