#pragma once
// People detectors as front ends of the edge camera (the POM paper accepts
// any binary image whose blobs are people): boxes from OpenCV's HOG people
// detector or from a YOLO-style ONNX network run by cv::dnn, the decoding of
// such a network's output, and boxes drawn as a mask. Pure; this header needs
// only opencv_core (objdetect and dnn stay inside pomnet::edge_camera).

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "pomnet/edge_camera/pipeline_options.hpp"
#include "pomnet/status.hpp"

namespace pomnet::edge_camera {

struct PersonBox {
  cv::Rect2f box;   // pixels of the image given to detect()
  float score = 0;
};

class PeopleDetector {
 public:
  virtual ~PeopleDetector() = default;
  // The people in `image` (BGR, 8-bit). Fails (one line) only when the
  // detector's own output is unusable.
  virtual Result<std::vector<PersonBox>> detect(const cv::Mat& image) = 0;
};

// HOG + linear SVM: cv::HOGDescriptor with getDefaultPeopleDetector() (64x128
// window: people from about 100 px tall), detectMultiScale with stride 8x8,
// scale step 1.05, grouping 2; boxes whose SVM score is >= hog_threshold.
std::unique_ptr<PeopleDetector> make_hog_detector(const PipelineOptions& options);

// A YOLO-style person detector from options.dnn_model (ONNX, read by
// cv::dnn::readNetFromONNX, run on the CPU). The image is letterboxed into
// dnn_width x dnn_height (scaled to fit, centred on grey 114), as a blob
// RGB / 255; the output is decoded by decode_yolo(). Tried once on a grey
// image here: a file that is missing, does not load or gives an output that
// cannot be decoded fails, naming the file.
Result<std::unique_ptr<PeopleDetector>> make_dnn_detector(const PipelineOptions& options);

// The detector of options.front_end (hog or dnn, alone or +bgsub).
Result<std::unique_ptr<PeopleDetector>> make_detector(const PipelineOptions& options);

struct YoloDecodeOptions {
  DnnLayout layout = DnnLayout::kAuto;
  int person_class = 0;
  float threshold = 0.4f;  // minimum score
  float nms = 0.45f;       // non-maximum suppression IoU
  cv::Size input{640, 640};  // network input size: boxes given in 0..1 are scaled to it
};
// A YOLO-style output tensor (CV_32F, see DnnLayout: [1, N, 5 + C], [N, 5 + C]
// or [1, 4 + C, N]; box centre x, y, width, height in input pixels, or all
// in 0..1) to the person boxes scoring >= threshold, after non-maximum
// suppression, in input pixels. Fails naming the shape when it does not fit
// the layout or has no column for person_class.
Result<std::vector<PersonBox>> decode_yolo(const cv::Mat& output, const YoloDecodeOptions& options);

// How an image of size `image` sits in a letterboxed network input: scaled
// by `scale`, placed at `offset`; a box goes back by (p - offset) / scale.
struct Letterbox {
  double scale = 1;
  cv::Point2d offset;
  cv::Size scaled;  // the image's size inside the input
};
Letterbox letterbox_for(cv::Size image, cv::Size input);

// Fills `mask` (CV_8UC1, its own size) with the boxes, 255 inside, each grown
// by margin * its width / height on every side; boxes are in pixels of an
// image of size `from` and are scaled to the mask's size (cv::resize's
// convention). The mask is cleared first.
void draw_boxes(const std::vector<PersonBox>& boxes, cv::Size from, double margin, cv::Mat& mask);

}  // namespace pomnet::edge_camera
