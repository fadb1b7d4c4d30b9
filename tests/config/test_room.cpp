// Room description parsing and validation: every rule, with the message
// naming the file, the line and the field.
#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "pomnet/config/room.hpp"

namespace pomnet::config {
namespace {

// Line numbers matter: tests below point at them.
constexpr const char* kBase =
    "id: \"lab\"\n"                                        // 1
    "grid { size_x: 4 size_y: 3 cell_size: 0.25 }\n"       // 2
    "cameras {\n"                                          // 3
    "  id: \"a\"\n"                                        // 4
    "  image_width: 640\n"                                 // 5
    "  image_height: 480\n"                                // 6
    "  intrinsics { fx: 500 fy: 500 cx: 320 cy: 240 }\n"   // 7
    "  pose {\n"                                           // 8
    "    position { x: 0 y: 0 z: 2 }\n"                    // 9
    "    look_at { x: 2 y: 1.5 z: 1 }\n"                   // 10
    "  }\n"                                                // 11
    "}\n";                                                 // 12

constexpr const char* kFile = "test.textproto";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at == std::string::npos) throw std::logic_error("test bug: no \"" + from + "\" in the text");
  text.replace(at, from.size(), to);
  return text;
}

// The error of parsing `text`; fails the test when it parses.
std::string error_of(const std::string& text) {
  auto r = parse_room(text, kFile);
  EXPECT_FALSE(r.ok()) << "expected an error for:\n" << text;
  return r.ok() ? std::string() : r.error();
}

#define EXPECT_HAS(haystack, needle) \
  EXPECT_NE((haystack).find(needle), std::string::npos) << "no \"" << (needle) << "\" in:\n" << (haystack)

TEST(ParseRoom, BaseIsValidAndDefaultsAreFilled) {
  auto r = parse_room(kBase, kFile);
  ASSERT_TRUE(r.ok()) << r.error();
  const Room& room = *r;
  EXPECT_EQ(room.id(), "lab");
  ASSERT_EQ(room.cameras_size(), 1);
  const Camera& c = room.cameras(0);
  EXPECT_TRUE(c.has_view_width());
  EXPECT_EQ(c.view_width(), 640u);
  EXPECT_EQ(c.view_height(), 480u);
  EXPECT_TRUE(c.has_fps());
  EXPECT_EQ(c.fps(), 25);
  EXPECT_TRUE(c.pose().has_up());
  EXPECT_EQ(c.pose().up().z(), 1);
  EXPECT_TRUE(room.grid().has_origin_x());
  EXPECT_TRUE(room.person().has_height());
  EXPECT_DOUBLE_EQ(room.person().height(), 1.8);
  EXPECT_DOUBLE_EQ(room.person().width(), 0.5);
  EXPECT_TRUE(room.fusion().has_prior());
  EXPECT_DOUBLE_EQ(room.fusion().prior(), 0.01);
  EXPECT_DOUBLE_EQ(room.fusion().smoothing(), 0.8);
  EXPECT_EQ(room.fusion().max_iterations(), 100u);
  EXPECT_DOUBLE_EQ(room.fusion().align_tolerance(), 0.02);  // half of 1/25 s
  EXPECT_TRUE(room.uwb().has_scale());
  EXPECT_DOUBLE_EQ(room.uwb().scale(), 1.0);
}

TEST(ParseRoom, ExplicitValuesAreKept) {
  auto r = parse_room(std::string(kBase) + "fusion { prior: 0.05 align_tolerance: 0.005 }\n", kFile);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_DOUBLE_EQ(r->fusion().prior(), 0.05);
  EXPECT_DOUBLE_EQ(r->fusion().align_tolerance(), 0.005);
}

TEST(ParseRoom, RoomToTextRoundTrips) {
  auto r = parse_room(kBase, kFile);
  ASSERT_TRUE(r.ok()) << r.error();
  const std::string text = room_to_text(*r);
  auto again = parse_room(text, "printed");
  ASSERT_TRUE(again.ok()) << again.error() << "\n" << text;
  EXPECT_EQ(again->SerializeAsString(), r->SerializeAsString());
}

TEST(ParseRoom, SyntaxErrorsGiveFileLineColumn) {
  const std::string e = error_of(replaced(kBase, "  image_height: 480\n", "  image_height 480 }}\n"));
  EXPECT_HAS(e, "test.textproto:6:");
  const std::string unknown = error_of(replaced(kBase, "  image_height: 480\n", "  image_heigth: 480\n"));
  EXPECT_HAS(unknown, "test.textproto:6:");
  EXPECT_HAS(unknown, "image_heigth");
  const std::string negative = error_of(replaced(kBase, "image_width: 640", "image_width: -640"));
  EXPECT_HAS(negative, "test.textproto:5:");
}

struct Rule {
  const char* name;
  std::string text;                  // the room, broken in one way
  std::vector<std::string> expect;   // substrings of the error
};

class Rules : public ::testing::TestWithParam<Rule> {};

TEST_P(Rules, RejectedWithFileLineAndField) {
  const std::string e = error_of(GetParam().text);
  for (const auto& want : GetParam().expect) EXPECT_HAS(e, want);
}

std::string with(const std::string& from, const std::string& to) { return replaced(kBase, from, to); }
std::string plus(const std::string& extra) { return std::string(kBase) + extra; }
const std::string kCam0 = "cameras[0].";

INSTANTIATE_TEST_SUITE_P(
    Config, Rules,
    ::testing::Values(
        Rule{"missing_room_id", with("id: \"lab\"\n", "\n"), {"test.textproto:1:1: id: required field is missing"}},
        Rule{"bad_room_id", with("id: \"lab\"", "id: \"lab 1\""), {"test.textproto:1:1: id: must be", "[A-Za-z0-9_-]", "\"lab 1\""}},
        Rule{"missing_grid", with("grid { size_x: 4 size_y: 3 cell_size: 0.25 }\n", "\n"),
             {"test.textproto:1:1: grid: required field is missing"}},
        Rule{"missing_size_x", with("size_x: 4 ", ""), {"test.textproto:2:1: grid.size_x: required field is missing"}},
        Rule{"zero_size_y", with("size_y: 3", "size_y: 0"), {"test.textproto:2:", "grid.size_y: must be > 0, got 0"}},
        Rule{"zero_cell_size", with("cell_size: 0.25", "cell_size: 0"), {"test.textproto:2:", "grid.cell_size: must be > 0, got 0"}},
        Rule{"negative_cell_size", with("cell_size: 0.25", "cell_size: -0.2"), {"test.textproto:2:", "grid.cell_size: must be > 0, got -0.2"}},
        Rule{"nan_cell_size", with("cell_size: 0.25", "cell_size: nan"), {"test.textproto:2:", "grid.cell_size: must be > 0, got nan"}},
        Rule{"too_many_cells", with("cell_size: 0.25", "cell_size: 0.001"), {"test.textproto:2:", "grid.cell_size:", "cells, more than 1000000"}},
        Rule{"no_cameras", "id: \"lab\"\ngrid { size_x: 4 size_y: 3 cell_size: 0.25 }\n",
             {"test.textproto:1:1: cameras: at least one camera is required"}},
        Rule{"missing_camera_id", with("  id: \"a\"\n", "\n"), {"test.textproto:3:1: cameras[0].id: required field is missing"}},
        Rule{"bad_camera_id", with("  id: \"a\"", "  id: \"a/b\""), {"test.textproto:4:3: cameras[0].id: must be", "\"a/b\""}},
        Rule{"duplicate_camera_id", std::string(kBase) + std::string(kBase).substr(std::string(kBase).find("cameras {")),
             {"test.textproto:14:3: cameras[1].id: duplicate camera id \"a\" (first at line 4)"}},
        Rule{"missing_image_width", with("  image_width: 640\n", "\n"), {"test.textproto:3:1: cameras[0].image_width: required field is missing"}},
        Rule{"zero_image_height", with("image_height: 480", "image_height: 0"),
             {"test.textproto:6:3: cameras[0].image_height: must be in [1, 16384], got 0 (camera \"a\")"}},
        Rule{"view_larger_than_image", with("  image_height: 480\n", "  image_height: 480\n  view_width: 800 view_height: 480\n"),
             {"test.textproto:7:3: cameras[0].view_width: view_width 800 is larger than image_width 640"}},
        Rule{"view_height_alone", with("  image_height: 480\n", "  image_height: 480\n  view_height: 240\n"),
             {"test.textproto:7:3: cameras[0].view_height: set view_width and view_height together"}},
        Rule{"zero_view", with("  image_height: 480\n", "  image_height: 480\n  view_width: 0 view_height: 240\n"),
             {"test.textproto:7:3: cameras[0].view_width: must be in [1, 16384], got 0"}},
        Rule{"missing_intrinsics", with("  intrinsics { fx: 500 fy: 500 cx: 320 cy: 240 }\n", "\n"),
             {"test.textproto:3:1: cameras[0].intrinsics: required field is missing"}},
        Rule{"negative_fx", with("fx: 500", "fx: -500"), {"test.textproto:7:16: cameras[0].intrinsics.fx: must be > 0, got -500"}},
        Rule{"missing_fy", with("fy: 500 ", ""), {"test.textproto:7:3: cameras[0].intrinsics.fy: required field is missing"}},
        Rule{"missing_cx", with("cx: 320 ", ""), {"test.textproto:7:3: cameras[0].intrinsics.cx: required field is missing"}},
        Rule{"cy_outside_image", with("cy: 240", "cy: 900"), {"test.textproto:7:", "cameras[0].intrinsics.cy: must be in [0, 480], got 900"}},
        Rule{"distortion_count", with("  image_height: 480\n", "  image_height: 480\n  distortion: [-0.2, 0.05, 0.001]\n"),
             {"test.textproto:7:3: cameras[0].distortion: needs 0, 4, 5, 8, 12 or 14 coefficients", "got 3"}},
        Rule{"distortion_nan", with("  image_height: 480\n", "  image_height: 480\n  distortion: [-0.2, nan, 0, 0]\n"),
             {"test.textproto:7:", "cameras[0].distortion: coefficient 1 must be finite"}},
        Rule{"missing_pose",
             with("  pose {\n    position { x: 0 y: 0 z: 2 }\n    look_at { x: 2 y: 1.5 z: 1 }\n  }\n", ""),
             {"test.textproto:3:1: cameras[0].pose: required field is missing"}},
        Rule{"both_pose_forms", with("    look_at { x: 2 y: 1.5 z: 1 }\n", "    look_at { x: 2 y: 1.5 z: 1 }\n    rvec: [0, 0, 0] tvec: [0, 0, 1]\n"),
             {"test.textproto:8:3: cameras[0].pose: give either position + look_at (+ up) or rvec + tvec, not both"}},
        Rule{"neither_pose_form", with("    position { x: 0 y: 0 z: 2 }\n    look_at { x: 2 y: 1.5 z: 1 }\n", ""),
             {"test.textproto:8:3: cameras[0].pose: give position + look_at (+ up) or rvec + tvec"}},
        Rule{"missing_look_at", with("    look_at { x: 2 y: 1.5 z: 1 }\n", ""),
             {"test.textproto:8:3: cameras[0].pose.look_at: required with position"}},
        Rule{"rvec_two_values", with("    position { x: 0 y: 0 z: 2 }\n    look_at { x: 2 y: 1.5 z: 1 }\n", "    rvec: [0, 0] tvec: [0, 0, 1]\n"),
             {"test.textproto:9:5: cameras[0].pose.rvec: needs 3 values, got 2"}},
        Rule{"tvec_four_values", with("    position { x: 0 y: 0 z: 2 }\n    look_at { x: 2 y: 1.5 z: 1 }\n", "    rvec: [0, 0, 0]\n    tvec: [0, 0, 1, 2]\n"),
             {"test.textproto:10:5: cameras[0].pose.tvec: needs 3 values, got 4"}},
        Rule{"look_at_is_position", with("look_at { x: 2 y: 1.5 z: 1 }", "look_at { x: 0 y: 0 z: 2 }"),
             {"test.textproto:10:5: cameras[0].pose.look_at: look_at must differ from position"}},
        Rule{"looking_straight_down_with_default_up", with("look_at { x: 2 y: 1.5 z: 1 }", "look_at { x: 0 y: 0 z: 0 }"),
             {"test.textproto:10:5: cameras[0].pose.look_at: up must not be parallel to the viewing direction"}},
        Rule{"zero_up", with("    look_at { x: 2 y: 1.5 z: 1 }\n", "    look_at { x: 2 y: 1.5 z: 1 }\n    up { }\n"),
             {"test.textproto:11:5: cameras[0].pose.up: up must not be zero"}},
        Rule{"zero_fps", with("  image_height: 480\n", "  image_height: 480\n  fps: 0\n"),
             {"test.textproto:7:3: cameras[0].fps: must be > 0, got 0"}},
        Rule{"camera_misses_grid", with("look_at { x: 2 y: 1.5 z: 1 }", "look_at { x: -2 y: -1.5 z: 1 }"),
             {"test.textproto:8:3: cameras[0].pose: the camera sees no grid cell", "(camera \"a\")"}},
        Rule{"camera_looks_at_ceiling", with("look_at { x: 2 y: 1.5 z: 1 }", "look_at { x: 2 y: 1.5 z: 30 }"),
             {"test.textproto:8:3: cameras[0].pose: the camera sees no grid cell"}},
        Rule{"zero_person_height", plus("person { height: 0 }\n"), {"test.textproto:13:10: person.height: must be > 0, got 0"}},
        Rule{"negative_person_width", plus("person {\n  width: -1\n}\n"), {"test.textproto:14:3: person.width: must be > 0, got -1"}},
        Rule{"zero_uwb_scale", plus("uwb { scale: 0 }\n"), {"test.textproto:13:7: uwb.scale: must be > 0, got 0"}},
        Rule{"negative_uwb_margin", plus("uwb { margin: -1 }\n"), {"test.textproto:13:7: uwb.margin: must be >= 0, got -1"}},
        Rule{"missing_tag_id", plus("uwb {\n  tags { person: \"x\" }\n}\n"), {"test.textproto:14:3: uwb.tags[0].id: required field is missing"}},
        Rule{"duplicate_tag_id", plus("uwb {\n  tags { id: \"1\" }\n  tags { id: \"1\" }\n}\n"),
             {"test.textproto:15:10: uwb.tags[1].id: duplicate tag id \"1\" (also uwb.tags[0])"}},
        Rule{"prior_one", plus("fusion { prior: 1 }\n"), {"test.textproto:13:10: fusion.prior: must be in (0, 1), got 1"}},
        Rule{"prior_zero", plus("fusion {\n  prior: 0\n}\n"), {"test.textproto:14:3: fusion.prior: must be in (0, 1), got 0"}},
        Rule{"smoothing_one", plus("fusion { smoothing: 1 }\n"), {"test.textproto:13:", "fusion.smoothing: must be in [0, 1), got 1"}},
        Rule{"negative_smoothing", plus("fusion { smoothing: -0.1 }\n"), {"test.textproto:13:", "fusion.smoothing: must be in [0, 1), got -0.1"}},
        Rule{"zero_tolerance", plus("fusion { tolerance: 0 }\n"), {"test.textproto:13:", "fusion.tolerance: must be > 0, got 0"}},
        Rule{"zero_sigma", plus("fusion { sigma_image_density: 0 }\n"), {"fusion.sigma_image_density: must be > 0"}},
        Rule{"unexplained_one", plus("fusion { unexplained: 1 }\n"), {"fusion.unexplained: must be in [0, 1), got 1"}},
        Rule{"zero_max_iterations", plus("fusion { max_iterations: 0 }\n"), {"fusion.max_iterations: must be >= 1, got 0"}},
        Rule{"zero_stable_iterations", plus("fusion { stable_iterations: 0 }\n"), {"fusion.stable_iterations: must be >= 1, got 0"}},
        Rule{"proba_ignored_zero", plus("fusion { proba_ignored: 0 }\n"), {"fusion.proba_ignored: must be in (0, 1], got 0"}},
        Rule{"zero_uwb_beta", plus("fusion { uwb_beta: 0 }\n"), {"fusion.uwb_beta: must be > 0, got 0"}},
        Rule{"negative_uwb_alpha", plus("fusion { uwb_alpha: -1 }\n"), {"fusion.uwb_alpha: must be >= 0, got -1"}},
        Rule{"zero_uwb_window", plus("fusion { uwb_window: 0 }\n"), {"fusion.uwb_window: must be > 0, got 0"}},
        Rule{"threshold_one", plus("fusion { detection_threshold: 1 }\n"), {"fusion.detection_threshold: must be in (0, 1), got 1"}},
        Rule{"zero_tag_radius", plus("fusion { tag_radius: 0 }\n"), {"fusion.tag_radius: must be > 0, got 0"}},
        Rule{"zero_align_tolerance", plus("fusion { align_tolerance: 0 }\n"), {"fusion.align_tolerance: must be > 0, got 0"}},
        Rule{"zero_deadline", plus("fusion { deadline: 0 }\n"), {"test.textproto:13:10: fusion.deadline: must be > 0, got 0"}}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(ParseRoom, ReportsEveryProblemOnItsOwnLine) {
  std::string text = with("cell_size: 0.25", "cell_size: 0");
  text = replaced(text, "fx: 500", "fx: 0");
  text += "fusion { prior: 2 }\n";
  const std::string e = error_of(text);
  EXPECT_HAS(e, "test.textproto:2:");
  EXPECT_HAS(e, "\ntest.textproto:7:");
  EXPECT_HAS(e, "\ntest.textproto:13:");
  EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 2) << e;
}

TEST(ValidateRoom, CodeBuiltRoomsGetMessagesWithoutLines) {
  auto parsed = parse_room(kBase, kFile);
  ASSERT_TRUE(parsed.ok());
  Room room = *parsed;
  room.mutable_cameras(0)->set_fps(-1);
  auto r = validate_room(room, "built");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error(), "built: cameras[0].fps: must be > 0, got -1 (camera \"a\")");
  EXPECT_TRUE(validate_room(*parsed).ok());
}

TEST(LoadRoom, NamesTheFileItReads) {
  const auto dir = std::filesystem::temp_directory_path() / ("pomnet-test-config-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / "broken.textproto";
  {
    std::ofstream out(path);
    out << with("fx: 500", "fx: -1");
  }
  auto r = load_room(path);
  ASSERT_FALSE(r.ok());
  EXPECT_HAS(r.error(), path.string() + ":7:");
  EXPECT_HAS(r.error(), "cameras[0].intrinsics.fx");
  {
    std::ofstream out(path);
    out << kBase;
  }
  EXPECT_TRUE(load_room(path).ok());
  std::filesystem::remove_all(dir);
  auto missing = load_room(dir / "nope.textproto");
  ASSERT_FALSE(missing.ok());
  EXPECT_HAS(missing.error(), "nope.textproto: cannot open");
}

}  // namespace
}  // namespace pomnet::config
