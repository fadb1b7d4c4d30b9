// pomnet import --calibration: every kind of calibration file, end to end:
// written here, imported into a room, loaded with load_room and projected by
// CameraModel exactly as cv::projectPoints projects with the original values.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <string>
#include <vector>

#include "calibrate_test_util.hpp"
#include "pomnet/config/room.hpp"
#include "pomnet/geometry.hpp"

namespace pomnet::testing_calibrate {
namespace {

std::string list(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ", ") + num(x);
  return "[" + s + "]";
}

class ImportCalibration : public ::testing::Test {
 protected:
  void SetUp() override {
    room_ = dir_ / "room.textproto";
    // A camera still without image size or intrinsics; any pose.
    original_ = room_text(rough_pose_text());
    write_file(room_, original_);
  }

  // The imported camera projects as cv::projectPoints does with the original
  // K, distortion, rvec and tvec (in metres).
  void expect_projects_as_known() {
    auto room = config::load_room(room_);
    ASSERT_TRUE(room.ok()) << room.error();
    auto model = geometry::CameraModel::from_config(room->cameras(0));
    ASSERT_TRUE(model.ok()) << model.error();
    EXPECT_EQ(model->image_width(), 640);
    EXPECT_EQ(model->image_height(), 480);
    const auto pts = survey_points();
    const auto expected = cam_.project(pts);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const auto got = model->project({pts[i].x, pts[i].y, pts[i].z});
      ASSERT_TRUE(got.has_value());
      EXPECT_NEAR(got->x(), expected[i].x, 1e-6) << "point " << i;
      EXPECT_NEAR(got->y(), expected[i].y, 1e-6) << "point " << i;
    }
  }

  std::vector<double> K_flat() const { return std::vector<double>(cam_.K.val, cam_.K.val + 9); }
  std::string K_nested() const {
    const auto& k = cam_.K;
    return "[" + list({k(0, 0), k(0, 1), k(0, 2)}) + ", " + list({k(1, 0), k(1, 1), k(1, 2)}) +
           ", " + list({k(2, 0), k(2, 1), k(2, 2)}) + "]";
  }

  TempDir dir_;
  KnownCamera cam_;
  fs::path room_;
  std::string original_;
};

// OpenCV's calibration sample style: one YAML file with everything, metres.
TEST_F(ImportCalibration, OpenCvYaml) {
  const auto path = dir_ / "calib.yml";
  {
    cv::FileStorage fs(path.string(), cv::FileStorage::WRITE);
    fs << "image_width" << 640 << "image_height" << 480;
    fs << "camera_matrix" << cv::Mat(cam_.K);
    fs << "distortion_coefficients" << cv::Mat(cam_.distortion).reshape(1, 5);
    fs << "rvec" << cv::Mat(cam_.rvec) << "tvec" << cv::Mat(cam_.tvec).t();  // 3x1 and 1x3
  }
  const auto r =
      import({"--calibration", path.string(), "--room", room_.string(), "--camera", "cam"});
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  EXPECT_HAS(r.out, "camera centre in the room: (-0.5000, -0.6000, 2.5000) m");
  expect_projects_as_known();
  EXPECT_EQ(read_file(dir_ / "room.textproto.bak"), original_);
}

// EPFL / Wildtrack: intr_<cam>.xml (FileStorage matrices) + extr_<cam>.xml
// (space-separated rvec and tvec, tvec in centimetres), no image size.
TEST_F(ImportCalibration, WildtrackXmlPairInCentimetres) {
  const auto intr = dir_ / "intr_CVLab1.xml";
  {
    cv::FileStorage fs(intr.string(), cv::FileStorage::WRITE);
    fs << "camera_matrix" << cv::Mat(cam_.K);
    fs << "distortion_coefficients" << cv::Mat(cam_.distortion).reshape(1, 1);
  }
  const auto extr = dir_ / "extr_CVLab1.xml";
  const cv::Vec3d t_cm = cam_.tvec * 100.0;
  write_file(extr, "<?xml version=\"1.0\"?>\n<opencv_storage>\n<rvec>" + num(cam_.rvec[0]) + " " +
                       num(cam_.rvec[1]) + " " + num(cam_.rvec[2]) + "</rvec>\n<tvec>" +
                       num(t_cm[0]) + " " + num(t_cm[1]) + " " + num(t_cm[2]) +
                       "</tvec>\n</opencv_storage>\n");
  auto r = import({"--calibration", intr.string(), "--calibration", extr.string(), "--room",
                   room_.string(), "--camera", "cam", "--unit", "cm"});
  EXPECT_EQ(r.code, 1) << "no image size anywhere";
  EXPECT_HAS(r.err, "room.textproto: camera \"cam\" has no image_width/image_height");
  EXPECT_HAS(r.err, "--image-size WxH");
  r = import({"--calibration", intr.string(), "--calibration", extr.string(), "--room",
              room_.string(), "--camera", "cam", "--unit", "cm", "--image-size", "640x480"});
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  expect_projects_as_known();
}

// JSON with K as 9 flat numbers, a rotation matrix R and t in millimetres.
TEST_F(ImportCalibration, JsonWithRotationMatrixInMillimetres) {
  cv::Matx33d R;
  cv::Rodrigues(cam_.rvec, R);
  const cv::Vec3d t_mm = cam_.tvec * 1000.0;
  const auto path = dir_ / "cam.json";
  write_file(path, "{\n  \"width\": 640, \"height\": 480,\n  \"K\": " + list(K_flat()) +
                       ",\n  \"dist\": " + list(cam_.distortion) + ",\n  \"R\": [" +
                       list({R(0, 0), R(0, 1), R(0, 2)}) + ", " +
                       list({R(1, 0), R(1, 1), R(1, 2)}) + ", " +
                       list({R(2, 0), R(2, 1), R(2, 2)}) +
                       "],\n  \"t\": " + list({t_mm[0], t_mm[1], t_mm[2]}) + "\n}\n");
  const auto r = import({"--calibration", path.string(), "--room", room_.string(), "--camera",
                         "cam", "--unit", "mm"});
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  expect_projects_as_known();
}

// JSON with K nested, D and rvec / tvec in metres.
TEST_F(ImportCalibration, JsonWithRvec) {
  const auto path = dir_ / "cam.json";
  write_file(path, "{\n  \"image_width\": 640, \"image_height\": 480,\n  \"K\": " + K_nested() +
                       ",\n  \"D\": " + list(cam_.distortion) +
                       ",\n  \"rvec\": " + list({cam_.rvec[0], cam_.rvec[1], cam_.rvec[2]}) +
                       ",\n  \"tvec\": " + list({cam_.tvec[0], cam_.tvec[1], cam_.tvec[2]}) +
                       "\n}\n");
  const auto r =
      import({"--calibration", path.string(), "--room", room_.string(), "--camera", "cam"});
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  expect_projects_as_known();
}

// Only intrinsics: the pose (and the rest of the block) is kept.
TEST_F(ImportCalibration, IntrinsicsOnlyKeepThePose) {
  write_file(
      room_,
      room_text("  image_width: 640 image_height: 480\n  intrinsics { fx: 1 fy: 1 cx: 1 cy: 1 }\n" +
                cam_.rvec_pose_text() + "  fps: 12.5\n"));
  const auto path = dir_ / "intr.yml";
  {
    cv::FileStorage fs(path.string(), cv::FileStorage::WRITE);
    fs << "cameraMatrix" << cv::Mat(cam_.K) << "distCoeffs" << cv::Mat(cam_.distortion);
  }
  const auto r =
      import({"--calibration", path.string(), "--room", room_.string(), "--camera", "cam"});
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  expect_projects_as_known();
  auto room = config::load_room(room_);
  ASSERT_TRUE(room.ok()) << room.error();
  EXPECT_EQ(room->cameras(0).fps(), 12.5);
}

// A camera matrix alone: the camera's old distortion does not belong to it.
TEST_F(ImportCalibration, CameraMatrixWithoutDistortionClearsIt) {
  write_file(room_, room_text(cam_.intrinsics_text() + cam_.rvec_pose_text()));
  const auto path = dir_ / "k.json";
  write_file(path, "{ \"K\": " + K_nested() + " }\n");
  const auto r =
      import({"--calibration", path.string(), "--room", room_.string(), "--camera", "cam"});
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  EXPECT_HAS(r.out, "no distortion in the calibration files");
  auto room = config::load_room(room_);
  ASSERT_TRUE(room.ok()) << room.error();
  EXPECT_EQ(room->cameras(0).distortion_size(), 0);
  EXPECT_EQ(room->cameras(0).intrinsics().fx(), cam_.K(0, 0));
}

// Found by the fuzzer (tests/calibrate/fuzz_calibration.cpp): OpenCV
// allocates an opencv-matrix's rows x cols before reading its data, so a
// 200-byte file claiming 100000 x 100000 asked for 80 GB. Now refused first.
TEST_F(ImportCalibration, MatrixClaimingMoreElementsThanItsDataIsRefused) {
  const auto path = dir_ / "huge.yml";
  write_file(
      path,
      "%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n   rows: 100000\n   cols: 100000\n   dt: d\n"
      "   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]\n");
  auto r = import({"--calibration", path.string(), "--room", room_.string(), "--camera", "cam"});
  EXPECT_EQ(r.code, 1);
  EXPECT_HAS(r.err,
             "huge.yml: camera_matrix: an OpenCV matrix whose rows x cols does not match its data");
}

// Found by the fuzzer: a mangled YAML file (kept in the fuzz corpus) on which
// OpenCV's parser throws std::length_error, which ended the process.
TEST_F(ImportCalibration, FileOnWhichOpenCvThrowsAStandardExceptionIsAnError) {
  const std::string path =
      POMNET_SOURCE_DIR "/tests/calibrate/corpus/regression-opencv-length-error.yml";
  auto r = import({"--calibration", path, "--room", room_.string(), "--camera", "cam"});
  EXPECT_EQ(r.code, 1);
  EXPECT_HAS(r.err, "regression-opencv-length-error.yml: not a calibration file OpenCV can read");
}

// Found by the fuzzer: "<?xml c=" and NUL bytes made OpenCV's XML parser
// dereference null (a crash of pomnet import); a NUL byte is refused first.
TEST_F(ImportCalibration, FileWithANulByteNeverReachesOpenCv) {
  const std::string path =
      POMNET_SOURCE_DIR "/tests/calibrate/corpus/regression-opencv-xml-nul.xml";
  auto r = import({"--calibration", path, "--room", room_.string(), "--camera", "cam"});
  EXPECT_EQ(r.code, 1);
  EXPECT_HAS(
      r.err,
      "regression-opencv-xml-nul.xml: not a calibration file OpenCV can read (YAML, XML or JSON): "
      "a NUL byte at byte 8");
}

// Found by the fuzzer: an XML attribute without a quoted value makes OpenCV
// 4.6's XML parser dereference null. The file is parsed in a child process
// first: its crash becomes an error naming the file.
TEST_F(ImportCalibration, FileThatCrashesOpenCvsParserIsAnError) {
  const std::string path =
      POMNET_SOURCE_DIR "/tests/calibrate/corpus/regression-opencv-xml-attribute.xml";
  auto r = import({"--calibration", path, "--room", room_.string(), "--camera", "cam"});
  EXPECT_EQ(r.code, 1);
  EXPECT_HAS(
      r.err,
      "regression-opencv-xml-attribute.xml: not a calibration file OpenCV can read (YAML, XML or "
      "JSON): its parser crashed on it (signal 11)");
}

TEST_F(ImportCalibration, Errors) {
  const auto path = dir_ / "bad.json";
  write_file(path, "{ \"K\": [1, 2, 3], \"D\": [0, 0, 0, 0, 0] }\n");
  auto r = import({"--calibration", path.string(), "--room", room_.string(), "--camera", "cam"});
  EXPECT_EQ(r.code, 1);
  EXPECT_HAS(r.err, "bad.json: K: needs 3x3 numbers, got 1x3");

  write_file(path, "{ \"focal\": 500 }\n");
  r = import({"--calibration", path.string(), "--room", room_.string(), "--camera", "cam"});
  EXPECT_EQ(r.code, 1);
  EXPECT_HAS(r.err, "bad.json: no calibration in it");

  write_file(path, "{ \"D\": [0, 0, 0, 0, 0] }\n");
  r = import({"--calibration", path.string(), "--room", room_.string(), "--camera", "cam"});
  EXPECT_EQ(r.code, 1);
  EXPECT_HAS(r.err, "bad.json: gives a distortion but no file gives the camera matrix");

  write_file(path, "{ \"rvec\": [0, 0, 0] }\n");
  r = import({"--calibration", path.string(), "--room", room_.string(), "--camera", "cam"});
  EXPECT_EQ(r.code, 1);
  EXPECT_HAS(r.err, "bad.json: rvec: a rotation without a translation");

  write_file(path, "{ \"R\": [[1, 0, 0], [0, 2, 0], [0, 0, 1]], \"t\": [0, 0, 1] }\n");
  r = import({"--calibration", path.string(), "--room", room_.string(), "--camera", "cam"});
  EXPECT_EQ(r.code, 1);
  EXPECT_HAS(r.err, "bad.json: R: not a rotation matrix");

  write_file(path,
             "{ \"K\": " + K_nested() + ",\n \"image_width\": 640, \"image_height\": 480 }\n");
  r = import({"--calibration", path.string(), "--room", room_.string(), "--camera", "door"});
  EXPECT_EQ(r.code, 1);
  EXPECT_HAS(r.err, "room.textproto: no camera with id \"door\"");

  write_file(dir_ / "broken.yml", "%YAML:1.0\n---\nK: [1, 2,\n");
  r = import({"--calibration", (dir_ / "broken.yml").string(), "--room", room_.string(), "--camera",
              "cam"});
  EXPECT_EQ(r.code, 1);
  EXPECT_HAS(r.err, "broken.yml: not a calibration file OpenCV can read");

  r = import({"--calibration", (dir_ / "absent.yml").string(), "--room", room_.string(), "--camera",
              "cam"});
  EXPECT_EQ(r.code, 1);
  EXPECT_HAS(r.err, "absent.yml: cannot open the calibration file");
  EXPECT_EQ(read_file(room_), original_);

  r = import({"--calibration", path.string(), "--room", room_.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_HAS(r.err, "--calibration needs --camera");
  r = import({"--calibration", path.string(), "--room", room_.string(), "--camera", "cam", "--unit",
              "inch"});
  EXPECT_EQ(r.code, 2);
  r = import({"--help"});
  EXPECT_EQ(r.code, 0);
  for (const char* option : {"--calibration", "--camera", "--unit", "--image-size", "--dry-run",
                             "comments", ".bak", "intr_", "extr_"})
    EXPECT_HAS(r.out, option);
}

// The bug of an rvec + tvec pose: `pomnet import --write-pom` aborted (an
// uncaught std::invalid_argument, exit 134) on such a room.
TEST_F(ImportCalibration, WritePomFromAnRvecRoom) {
  write_file(room_, room_text(cam_.intrinsics_text() + cam_.rvec_pose_text()));
  const auto pom = dir_ / "out.pom";
  const auto r = import({"--room", room_.string(), "--write-pom", pom.string()});
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  EXPECT_TRUE(fs::exists(pom));
  EXPECT_HAS(read_file(pom), "RECTANGLE");
}

}  // namespace
}  // namespace pomnet::testing_calibrate
