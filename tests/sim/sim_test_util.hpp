#pragma once
// Scenes for the simulator's tests: the paper room, with a scenario given as text.
#include <gtest/gtest.h>

#include <string>

#include "pomnet/config/room.hpp"
#include "pomnet/sim/scene.hpp"

namespace pomnet::sim::testing {

inline config::Room paper_room(int keep_cameras = 4) {
  auto room = config::load_room(std::string(POMNET_SOURCE_DIR) + "/deploy/rooms/paper-room.textproto");
  EXPECT_TRUE(room.ok()) << room.error();
  config::Room r = room.ok() ? room.value() : config::Room{};
  while (r.cameras_size() > keep_cameras) r.mutable_cameras()->RemoveLast();
  return r;
}

inline Scene scene_from(const std::string& text, int keep_cameras = 4) {
  auto proto = parse_scenario_text(text, "test.textproto");
  EXPECT_TRUE(proto.ok()) << proto.error();
  auto scene = make_scene(proto.ok() ? proto.value() : proto::Scenario{}, paper_room(keep_cameras), "test");
  EXPECT_TRUE(scene.ok()) << scene.error();
  return scene.ok() ? std::move(scene).value() : Scene{};
}

}  // namespace pomnet::sim::testing
