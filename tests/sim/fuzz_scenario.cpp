// libFuzzer target for scenario files (tools/sim's scenario proto in text
// format): any text parsed with its line record and built into a scene
// against the paper room, as `pomnet sim` does; every walker of a scene that
// builds is then placed and posed at a few times of its run.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "pomnet/config/room.hpp"
#include "pomnet/sim/scene.hpp"
#include "pomnet/sim/world.hpp"

namespace {

const pomnet::config::Room& paper_room() {
  static const pomnet::config::Room room = [] {
    auto r = pomnet::config::load_room(POMNET_SOURCE_DIR "/deploy/rooms/paper-room.textproto");
    if (!r) {
      std::fprintf(stderr, "%s\n", r.error().c_str());
      std::abort();
    }
    return *r;
  }();
  return room;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto parsed = pomnet::sim::parse_scenario_with_lines(text, "fuzz.textproto");
  if (!parsed) return 0;
  auto scene =
      pomnet::sim::make_scene(parsed->scenario, paper_room(), "fuzz.textproto", parsed->lines);
  if (!scene) return 0;
  (void)scene->frame_count();
  const double span = std::min(scene->duration_s, 1e6);
  for (const auto& walker : scene->people) {
    for (double f : {0.0, 0.013, 0.37, 0.5, 0.99, 1.0}) {
      const auto state = pomnet::sim::walker_state(walker, f * span);
      (void)pomnet::sim::body_parts(walker, state);
    }
  }
  return 0;
}
