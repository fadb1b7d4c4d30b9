// People-detector front ends: YOLO output decoding on hand-made tensors (both
// layouts), the DNN loader's errors (no ONNX model on the build machines), the
// letterbox and box masks, the AND of boxes with background subtraction (a
// fake detector), HOG on a synthetic person.

#include "pomnet/edge_camera/detector.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include <opencv2/imgproc.hpp>

#include "pomnet/edge_camera/pipeline.hpp"
#include "test_util.hpp"

namespace pomnet::edge_camera {
namespace {

// A [1, N, 5 + C] tensor (YOLOv5) from rows of cx, cy, w, h, obj, scores...
cv::Mat v5_tensor(const std::vector<std::vector<float>>& rows) {
  const int n = static_cast<int>(rows.size()), a = static_cast<int>(rows[0].size());
  const int sizes[] = {1, n, a};
  cv::Mat t(3, sizes, CV_32F);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < a; ++j) t.ptr<float>()[i * a + j] = rows[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
  return t;
}

// A [1, 4 + C, N] tensor (YOLOv8) from the same per-candidate rows (no obj).
cv::Mat v8_tensor(const std::vector<std::vector<float>>& rows) {
  const int n = static_cast<int>(rows.size()), a = static_cast<int>(rows[0].size());
  const int sizes[] = {1, a, n};
  cv::Mat t(3, sizes, CV_32F);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < a; ++j) t.ptr<float>()[j * n + i] = rows[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
  return t;
}

TEST(DecodeYolo, V5LayoutObjectnessTimesClassNmsAndClassFilter) {
  // Classes: 0 person, 1 car.
  auto t = v5_tensor({
      {100, 200, 40, 120, 0.9f, 0.95f, 0.01f},  // person, 0.855
      {102, 198, 42, 118, 0.8f, 0.90f, 0.02f},  // the same person again: suppressed
      {400, 300, 50, 140, 0.6f, 0.80f, 0.10f},  // person, 0.48
      {300, 100, 80, 40, 0.9f, 0.05f, 0.95f},   // a car
      {500, 500, 30, 90, 0.5f, 0.5f, 0.0f},     // person 0.25 < threshold
      {0, 0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0, 0},  // N = 8 > 7: auto reads yolov5
  });
  YoloDecodeOptions o;
  o.threshold = 0.4f;
  auto boxes = decode_yolo(t, o);
  ASSERT_TRUE(boxes.ok()) << boxes.error();
  ASSERT_EQ(boxes->size(), 2u);
  EXPECT_NEAR((*boxes)[0].score, 0.855, 1e-4);
  EXPECT_NEAR((*boxes)[0].box.x, 80, 1e-3);
  EXPECT_NEAR((*boxes)[0].box.y, 140, 1e-3);
  EXPECT_NEAR((*boxes)[0].box.width, 40, 1e-3);
  EXPECT_NEAR((*boxes)[0].box.height, 120, 1e-3);
  EXPECT_NEAR((*boxes)[1].score, 0.48, 1e-4);
  // The same with the layout named; class 1 is the car.
  o.layout = DnnLayout::kYoloV5;
  EXPECT_EQ(decode_yolo(t, o)->size(), 2u);
  o.person_class = 1;
  auto cars = decode_yolo(t, o);
  ASSERT_TRUE(cars.ok());
  ASSERT_EQ(cars->size(), 1u);
  EXPECT_NEAR((*cars)[0].box.x, 260, 1e-3);
}

TEST(DecodeYolo, V8LayoutIsDetectedAndHasNoObjectness) {
  // 4 + 2 classes = 6 rows, 8 candidates (dims[1] < dims[2]: auto is yolov8).
  std::vector<std::vector<float>> rows(8, {10, 10, 4, 4, 0.0f, 0.0f});
  rows[3] = {320, 320, 64, 200, 0.7f, 0.1f};
  rows[5] = {100, 400, 30, 100, 0.1f, 0.9f};  // class 1
  auto t = v8_tensor(rows);
  ASSERT_EQ(t.size[1], 6);
  ASSERT_EQ(t.size[2], 8);
  YoloDecodeOptions o;
  auto boxes = decode_yolo(t, o);
  ASSERT_TRUE(boxes.ok()) << boxes.error();
  ASSERT_EQ(boxes->size(), 1u);
  EXPECT_NEAR((*boxes)[0].score, 0.7, 1e-5);
  EXPECT_NEAR((*boxes)[0].box.x, 288, 1e-3);
  EXPECT_NEAR((*boxes)[0].box.height, 200, 1e-3);
  // Named yolov8, the same; read as yolov5 (objectness in row 4) it is not.
  o.layout = DnnLayout::kYoloV8;
  EXPECT_EQ(decode_yolo(t, o)->size(), 1u);
  o.layout = DnnLayout::kYoloV5;
  auto wrong = decode_yolo(t, o);
  EXPECT_TRUE(!wrong.ok() || wrong->size() != 1u || (*wrong)[0].box.height != 200);
}

TEST(DecodeYolo, NormalisedBoxesAndTwoDimensionalOutput) {
  // [N, 5 + 1], boxes in 0..1 of a 320x320 input.
  cv::Mat t = (cv::Mat_<float>(2, 6) << 0.5f, 0.5f, 0.25f, 0.5f, 0.9f, 0.9f,  //
               0.1f, 0.1f, 0.05f, 0.1f, 0.1f, 0.9f);
  YoloDecodeOptions o;
  o.input = cv::Size(320, 320);
  auto boxes = decode_yolo(t, o);
  ASSERT_TRUE(boxes.ok()) << boxes.error();
  ASSERT_EQ(boxes->size(), 1u);
  EXPECT_NEAR((*boxes)[0].box.x, 120, 1e-3);
  EXPECT_NEAR((*boxes)[0].box.width, 80, 1e-3);
  EXPECT_NEAR((*boxes)[0].box.height, 160, 1e-3);
}

TEST(DecodeYolo, ShapesThatDoNotFitNameTheShape) {
  const int four[] = {1, 2, 3, 4};
  auto r = decode_yolo(cv::Mat(4, four, CV_32F, cv::Scalar(0)), {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("[1, 2, 3, 4]"), std::string::npos) << r.error();
  YoloDecodeOptions o;
  o.person_class = 7;
  r = decode_yolo(v5_tensor({{1, 1, 1, 1, 1, 1, 1}}), o);  // 2 classes
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("no class 7"), std::string::npos) << r.error();
  r = decode_yolo(cv::Mat(3, 3, CV_8U, cv::Scalar(0)), {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("float"), std::string::npos) << r.error();
}

TEST(DnnDetector, MissingOrBadModelFileIsNamed) {
  PipelineOptions o;
  o.front_end = FrontEnd::kDnn;
  o.dnn_model = "/nonexistent/person.onnx";
  auto d = make_dnn_detector(o);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().find("/nonexistent/person.onnx"), std::string::npos) << d.error();
  EXPECT_NE(d.error().find("no such file"), std::string::npos) << d.error();

  const auto dir = testing::temp_dir("dnn");
  const std::string junk = (dir / "junk.onnx").string();
  std::ofstream(junk) << "this is not a protobuf";
  d = make_dnn_detector([&] {
    PipelineOptions p = o;
    p.dnn_model = junk;
    return p;
  }());
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().find(junk), std::string::npos) << d.error();
  EXPECT_NE(d.error().find("cannot load"), std::string::npos) << d.error();
  EXPECT_EQ(d.error().find('\n'), std::string::npos) << d.error();

  // Through the pipeline: the same message, and no model at all is refused.
  o.dnn_model = junk;
  auto p = Pipeline::create(testing::camera(320, 240, 160, 120), o);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().find(junk), std::string::npos) << p.error();
  o.dnn_model.clear();
  p = Pipeline::create(testing::camera(320, 240, 160, 120), o);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().find("--dnn-model"), std::string::npos) << p.error();
  std::filesystem::remove_all(dir);
}

TEST(Letterbox, FitsAndCentres) {
  const Letterbox lb = letterbox_for(cv::Size(768, 576), cv::Size(640, 640));
  EXPECT_NEAR(lb.scale, 640.0 / 768, 1e-9);
  EXPECT_EQ(lb.scaled, cv::Size(640, 480));
  EXPECT_EQ(lb.offset, cv::Point2d(0, 80));
}

TEST(DrawBoxes, ScaledGrownAndClipped) {
  cv::Mat mask(120, 160, CV_8UC1, cv::Scalar(7));
  // Boxes in a 320x240 image: one inside, one over the right edge.
  draw_boxes({{cv::Rect2f(40, 40, 40, 100), 1.f}, {cv::Rect2f(300, 0, 40, 40), 1.f}}, cv::Size(320, 240), 0.1,
             mask);
  // First: x 36..84, y 30..150 in the image: 18..42 x 15..75 in the mask.
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(18, 15, 24, 60)) == 255), 24 * 60);
  EXPECT_EQ(mask.at<std::uint8_t>(14, 30), 0);
  EXPECT_EQ(mask.at<std::uint8_t>(30, 17), 0);
  EXPECT_EQ(mask.at<std::uint8_t>(30, 42), 0);
  // Second: clipped at the right edge.
  EXPECT_EQ(mask.at<std::uint8_t>(5, 159), 255);
  // Cleared elsewhere.
  EXPECT_EQ(mask.at<std::uint8_t>(100, 100), 0);
}

// A detector that reports fixed boxes, in the pixels of the image it is given.
class FixedDetector final : public PeopleDetector {
 public:
  explicit FixedDetector(std::vector<PersonBox> boxes) : boxes_(std::move(boxes)) {}
  Result<std::vector<PersonBox>> detect(const cv::Mat& image) override {
    sizes.push_back(image.size());
    return boxes_;
  }
  std::vector<cv::Size> sizes;

 private:
  std::vector<PersonBox> boxes_;
};

TEST(FrontEnds, BgsubAndBoxesIsTheirIntersection) {
  // Two moving objects; the detector sees a person only around the first:
  // the second (a rolling chair) is cut.
  PipelineOptions o;
  o.front_end = FrontEnd::kHogBgsub;
  o.box_margin = 0;
  const cv::Rect person(60, 40, 40, 140);
  auto detector = std::make_unique<FixedDetector>(std::vector<PersonBox>{{cv::Rect2f(person), 2.f}});
  FixedDetector* fixed = detector.get();
  auto p = Pipeline::create(testing::camera(320, 240, 160, 120), o, std::move(detector));
  ASSERT_TRUE(p.ok()) << p.error();
  testing::Scene scene(320, 240);
  for (int i = 0; i < 25; ++i) EXPECT_FALSE(p->process(scene.frame({}, i)).warm);
  EXPECT_TRUE(fixed->sizes.empty()) << "no detection during warm-up";
  cv::Mat f = scene.frame(person, 30);
  cv::rectangle(f, cv::Rect(200, 120, 60, 60), cv::Scalar(20, 240, 20), cv::FILLED);
  PipelineResult r = p->process(f);
  ASSERT_TRUE(r.warm);
  EXPECT_EQ(r.people_boxes, 1u);
  ASSERT_EQ(fixed->sizes.size(), 1u);
  EXPECT_EQ(fixed->sizes[0], cv::Size(320, 240));  // detect_scale 1: the full image
  EXPECT_GE(testing::iou(r.view_mask(cv::Rect(0, 0, 80, 120)),
                         [&] {
                           cv::Mat t = cv::Mat::zeros(120, 160, CV_8U);
                           t(cv::Rect(30, 20, 20, 70)).setTo(255);
                           return t;
                         }()(cv::Rect(0, 0, 80, 120))),
            0.85);
  EXPECT_EQ(cv::countNonZero(r.view_mask(cv::Rect(95, 55, 40, 40))), 0) << "the chair is not in a person box";
}

TEST(FrontEnds, DetectorOnlyHasNoWarmupAndDetectsEveryN) {
  PipelineOptions o;
  o.front_end = FrontEnd::kHog;
  o.detect_every = 3;
  o.detect_scale = 0.5;
  o.box_margin = 0;
  auto detector = std::make_unique<FixedDetector>(std::vector<PersonBox>{{cv::Rect2f(10, 10, 20, 60), 1.f}});
  FixedDetector* fixed = detector.get();
  auto p = Pipeline::create(testing::camera(320, 240, 160, 120), o, std::move(detector));
  ASSERT_TRUE(p.ok()) << p.error();
  testing::Scene scene(320, 240);
  for (int i = 0; i < 7; ++i) {
    PipelineResult r = p->process(scene.frame({}, i));
    ASSERT_TRUE(r.warm);
    // Boxes in the 160x120 detection image = the view: 20x60 view pixels.
    EXPECT_EQ(r.foreground_pixels, 20 * 60) << i;
  }
  EXPECT_EQ(fixed->sizes.size(), 3u);  // frames 0, 3, 6
  EXPECT_EQ(fixed->sizes[0], cv::Size(160, 120));
}

TEST(Hog, FindsASyntheticPedestrian) {
  // A dark upright figure (head, torso, arms, legs) on a light, lightly
  // textured background, 200 px tall: HOG's default people detector finds it.
  cv::Mat img(360, 480, CV_8UC3, cv::Scalar(190, 190, 190));
  cv::RNG rng(3);
  cv::Mat noise(img.size(), CV_8UC3);
  rng.fill(noise, cv::RNG::NORMAL, 0, 4);
  img += noise;
  const cv::Scalar dark(50, 45, 40);
  const int cx = 240, top = 80;
  cv::circle(img, cv::Point(cx, top + 14), 14, dark, cv::FILLED);                        // head
  cv::rectangle(img, cv::Rect(cx - 22, top + 30, 44, 80), dark, cv::FILLED);             // torso
  cv::line(img, cv::Point(cx - 22, top + 36), cv::Point(cx - 34, top + 104), dark, 10);  // arms
  cv::line(img, cv::Point(cx + 22, top + 36), cv::Point(cx + 34, top + 104), dark, 10);
  cv::line(img, cv::Point(cx - 10, top + 108), cv::Point(cx - 18, top + 196), dark, 16);  // legs
  cv::line(img, cv::Point(cx + 10, top + 108), cv::Point(cx + 18, top + 196), dark, 16);
  PipelineOptions o;
  o.hog_threshold = 0;
  auto hog = make_hog_detector(o);
  auto boxes = hog->detect(img);
  ASSERT_TRUE(boxes.ok());
  bool found = false;
  for (const PersonBox& b : *boxes) {
    const cv::Point2f c(b.box.x + b.box.width / 2, b.box.y + b.box.height / 2);
    if (std::abs(c.x - cx) < 40 && std::abs(c.y - (top + 100)) < 60 && b.box.height > 150) found = true;
  }
  EXPECT_TRUE(found) << boxes->size() << " boxes, none on the figure";
}

}  // namespace
}  // namespace pomnet::edge_camera
