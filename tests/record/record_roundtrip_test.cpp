// Round trip through a live run, every process real: pomnet sim renders a few
// seconds of the paper room, four pomnet-edge-camera processes play it into a
// pomnet-fusion-server over loopback DDS, and `pomnet record --foxglove`
// records silhouettes, occupancy and detections. Then:
//  - the fusion server's offline mode solves the recording (--mcap) and gets
//    the live run's detections (same sets, same counts, positions within the
//    tolerance), byte-identical on every run; --no-uwb re-solves it;
//  - `pomnet replay` of its silhouettes and UWB into a fresh fusion server
//    (another domain) gives the live detections too;
//  - the Foxglove view channels decode with protobuf from the FileDescriptorSet
//    stored in the file: the Grid has one cell per map cell, the SceneUpdate a
//    person where the detections put one.
#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>
#include <google/protobuf/dynamic_message.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "pomnet/child_process.hpp"
#include "pomnet/clock.hpp"
#include "pomnet/mcap/mcap.hpp"
#include "pomnet/record/record_common.hpp"
#include "../support/test_domain.hpp"

namespace pomnet {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
namespace pb = google::protobuf;

const std::string kRoom = POMNET_SOURCE_DIR "/deploy/rooms/paper-room.textproto";
const std::string kScenario = POMNET_SOURCE_DIR "/deploy/scenarios/paper.textproto";
const std::string kProfile = POMNET_SOURCE_DIR "/deploy/profiles/loopback.xml";
constexpr double kTolerance = 0.25;  // m: within a cell or so of the live position

struct Row {
  double x, y;
};

std::map<std::int64_t, std::vector<Row>> read_estimates(const fs::path& path) {
  std::map<std::int64_t, std::vector<Row>> sets;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string frame, t, x, y;
    std::getline(ss, frame, ',');
    std::getline(ss, t, ',');
    std::getline(ss, x, ',');
    std::getline(ss, y, ',');
    sets[std::stoll(t)].push_back({std::stod(x), std::stod(y)});
  }
  return sets;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A message of a protobuf schema stored in the file, decoded with nothing
// but that schema's FileDescriptorSet.
class SchemaDecoder {
 public:
  explicit SchemaDecoder(const mcap::Schema& schema) {
    pb::FileDescriptorSet set;
    EXPECT_TRUE(set.ParseFromString(schema.data)) << schema.name;
    for (const auto& f : set.file()) EXPECT_NE(pool_.BuildFile(f), nullptr) << f.name();
    descriptor_ = pool_.FindMessageTypeByName(schema.name);
    EXPECT_NE(descriptor_, nullptr) << schema.name;
  }
  std::unique_ptr<pb::Message> decode(const std::string& bytes) {
    if (!descriptor_) return nullptr;
    std::unique_ptr<pb::Message> m(factory_.GetPrototype(descriptor_)->New());
    EXPECT_TRUE(m->ParseFromString(bytes));
    return m;
  }

 private:
  pb::DescriptorPool pool_;
  pb::DynamicMessageFactory factory_;
  const pb::Descriptor* descriptor_ = nullptr;
};

const pb::Message& sub(const pb::Message& m, const char* field) {
  return m.GetReflection()->GetMessage(m, m.GetDescriptor()->FindFieldByName(field));
}
double dbl(const pb::Message& m, const char* field) {
  return m.GetReflection()->GetDouble(m, m.GetDescriptor()->FindFieldByName(field));
}

// Every live set solved with all four cameras must be found among `other`
// (set time -> detections) with as many detections, each within kTolerance;
// 90 % of them at least (the rest: a set that missed a camera's frame).
void expect_live_sets_found(const std::map<std::int64_t, std::vector<Row>>& live_sets,
                            const std::map<std::int64_t, std::size_t>& live_cameras,
                            const std::map<std::int64_t, std::vector<Row>>& other, const char* how) {
  std::size_t compared = 0, same = 0;
  for (const auto& [t, rows] : live_sets) {
    if (live_cameras.at(t) != 4) continue;  // a set solved at the deadline with a camera missing
    const auto it = other.find(t);
    if (it == other.end() && rows.empty()) continue;  // an empty set has no CSV row
    ++compared;
    if (it == other.end() || it->second.size() != rows.size()) continue;
    bool all = true;
    for (std::size_t k = 0; k < rows.size(); ++k)
      all &= std::hypot(rows[k].x - it->second[k].x, rows[k].y - it->second[k].y) <= kTolerance;
    same += all;
  }
  std::printf("live sets with 4 cameras: %zu, found %s with the same detections: %zu\n", compared, how, same);
  ASSERT_GE(compared, 5u);
  EXPECT_GE(static_cast<double>(same), 0.9 * static_cast<double>(compared))
      << same << " of " << compared << " live sets found " << how;
}

TEST(RecordRoundTrip, LiveRunRecordedThenSolvedOfflineOrReplayedGivesTheSameDetections) {
  const fs::path dir = fs::path(POMNET_BINARY_DIR) / "tests" / "record" / "tmp" / ("live_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    ChildProcess sim({POMNET_EXE, "sim", kScenario, "--out", (dir / "sim").string(), "--duration", "3",
                      "--no-masks", "--quiet"},
                     (dir / "sim.log").string());
    const auto code = sim.wait_for_exit(300s);
    ASSERT_TRUE(code && *code == 0) << sim.log();
  }
  const int domain = pomnet::test::unique_domain();
  const std::vector<std::string> dds{"--profile", kProfile, "--domain", std::to_string(domain)};
  auto with_dds = [&](std::vector<std::string> v) {
    v.insert(v.end(), dds.begin(), dds.end());
    return v;
  };
  const fs::path live = dir / "live.mcap";
  ChildProcess rec(with_dds({POMNET_EXE, "record", "--out", live.string(), "--quiet", "--foxglove", "--topics",
                             "pomnet/silhouettes,pomnet/uwb,pomnet/occupancy,pomnet/detections"}),
                   (dir / "record.log").string());
  ChildProcess server(with_dds({POMNET_FUSION_SERVER, "--room", kRoom}), (dir / "server.log").string());
  const TimeNs t0 = SystemClock::instance().now_ns() + 4 * kNsPerSecond;
  std::vector<std::unique_ptr<ChildProcess>> cameras;
  for (const char* cam : {"cam0", "cam1", "cam2", "cam3"})
    cameras.push_back(std::make_unique<ChildProcess>(
        with_dds({POMNET_EDGE_CAMERA, "--room", kRoom, "--camera", cam, "--source",
                  (dir / "sim" / "video" / (std::string(cam) + ".avi")).string(), "--start-time",
                  std::to_string(t0) + "ns"}),
        (dir / (std::string(cam) + ".log")).string()));
  for (auto& c : cameras) c->wait_for_exit(60s);
  std::this_thread::sleep_for(1500ms);  // the last sets and their recording
  ASSERT_EQ(server.stop(10s), 0) << server.log();
  ASSERT_EQ(rec.stop(10s), 0) << rec.log();

  // What the live server published, as recorded.
  auto file = mcap::read_file(live.string());
  ASSERT_TRUE(file.ok()) << file.error();
  std::map<std::int64_t, std::vector<Row>> live_sets;
  std::map<std::int64_t, std::size_t> live_cameras;
  std::map<std::int64_t, pomnet::OccupancyMap> maps;
  std::vector<std::pair<std::uint64_t, std::string>> grids, scenes;  // log time, bytes
  mcap::Schema grid_schema, scene_schema;
  std::size_t silhouettes = 0;
  for (const auto& m : file->messages) {
    const auto& ch = file->channels.at(m.channel_id);
    const auto& schema = file->schemas.at(ch.schema_id);
    if (ch.topic == "pomnet/detections") {
      pomnet::Detections d;
      ASSERT_TRUE(record::from_cdr(m.data, d));
      auto& rows = live_sets[d.set_time_ns()];
      for (const auto& det : d.detections()) rows.push_back({det.x(), det.y()});
      live_cameras[d.set_time_ns()] = d.cameras_used().size();
    } else if (ch.topic == "pomnet/occupancy") {
      pomnet::OccupancyMap o;
      ASSERT_TRUE(record::from_cdr(m.data, o));
      maps[o.set_time_ns()] = o;
    } else if (ch.topic == "pomnet/silhouettes") {
      ++silhouettes;
    } else if (schema.name == "foxglove.Grid") {
      EXPECT_EQ(ch.message_encoding, "protobuf");
      EXPECT_EQ(schema.encoding, "protobuf");
      grid_schema = schema;
      grids.emplace_back(m.log_time, m.data);
    } else if (schema.name == "foxglove.SceneUpdate") {
      scene_schema = schema;
      scenes.emplace_back(m.log_time, m.data);
    }
  }
  ASSERT_GT(silhouettes, 100u) << rec.log();
  ASSERT_GE(live_sets.size(), 10u) << server.log();
  ASSERT_EQ(grids.size(), maps.size());
  ASSERT_EQ(scenes.size(), live_sets.size());

  // Foxglove views, decoded from the schemas in the file.
  {
    SchemaDecoder grid_decoder(grid_schema), scene_decoder(scene_schema);
    const auto& map = maps.begin()->second;
    auto grid = grid_decoder.decode(grids.front().second);
    ASSERT_TRUE(grid);
    const auto* gd = grid->GetDescriptor();
    const auto* gr = grid->GetReflection();
    EXPECT_EQ(gr->GetUInt32(*grid, gd->FindFieldByName("column_count")), map.cells_x());
    const std::string data = gr->GetString(*grid, gd->FindFieldByName("data"));
    EXPECT_EQ(data.size(), 4u * map.cells_x() * map.cells_y());  // one float32 per cell
    EXPECT_EQ(gr->GetString(*grid, gd->FindFieldByName("frame_id")), "paper-room");
    EXPECT_NEAR(dbl(sub(*grid, "cell_size"), "x"), map.cell_size(), 1e-12);
    float p0 = 0;
    std::memcpy(&p0, data.data(), 4);
    EXPECT_EQ(p0, map.probability()[0]);
    // A SceneUpdate with people: its first cylinder stands on the first detection.
    bool checked = false;
    for (std::size_t i = 0; i < scenes.size() && !checked; ++i) {
      auto scene = scene_decoder.decode(scenes[i].second);
      ASSERT_TRUE(scene);
      const auto* sf = scene->GetDescriptor()->FindFieldByName("entities");
      const int n = scene->GetReflection()->FieldSize(*scene, sf);
      if (n == 0) continue;
      const auto& entity = scene->GetReflection()->GetRepeatedMessage(*scene, sf, 0);
      const auto* cf = entity.GetDescriptor()->FindFieldByName("cylinders");
      ASSERT_EQ(entity.GetReflection()->FieldSize(entity, cf), 1);
      const auto& pos = sub(sub(entity.GetReflection()->GetRepeatedMessage(entity, cf, 0), "pose"), "position");
      const auto* tf = entity.GetDescriptor()->FindFieldByName("texts");
      ASSERT_EQ(entity.GetReflection()->FieldSize(entity, tf), 1);
      // The same set in the CDR detections (log order: the i-th detections).
      auto it = live_sets.begin();
      std::advance(it, static_cast<long>(i));
      ASSERT_FALSE(it->second.empty());
      EXPECT_DOUBLE_EQ(dbl(pos, "x"), it->second[0].x);
      EXPECT_DOUBLE_EQ(dbl(pos, "y"), it->second[0].y);
      EXPECT_NEAR(dbl(pos, "z"), 0.9, 1e-9);
      EXPECT_EQ(n, static_cast<int>(it->second.size()));
      checked = true;
    }
    EXPECT_TRUE(checked) << "no SceneUpdate with a person";
  }

  // Offline from the recording: deterministic, and the live detections.
  auto offline = [&](const std::string& out, std::vector<std::string> extra) {
    std::vector<std::string> args{POMNET_FUSION_SERVER, "--offline", "--room", kRoom, "--mcap", live.string(),
                                  "--estimates", (dir / out).string()};
    args.insert(args.end(), extra.begin(), extra.end());
    ChildProcess p(args, (dir / (out + ".log")).string());
    const auto code = p.wait_for_exit(300s);
    EXPECT_TRUE(code && *code == 0) << p.log();
    return slurp(dir / out);
  };
  const std::string a = offline("a.csv", {});
  const std::string b = offline("b.csv", {});
  EXPECT_EQ(a, b) << "offline runs differ";
  ASSERT_GT(a.size(), 30u);
  const std::string no_uwb = offline("c.csv", {"--no-uwb", "--solver", "naive"});
  EXPECT_GT(no_uwb.size(), 30u);

  const auto solved = read_estimates(dir / "a.csv");
  expect_live_sets_found(live_sets, live_cameras, solved, "offline");

  // Replayed over DDS into a fresh fusion server (silhouettes and UWB only,
  // another domain): the live detections again.
  const int replay_domain = pomnet::test::unique_domain(1);
  const std::vector<std::string> dds2{"--profile", kProfile, "--domain", std::to_string(replay_domain)};
  auto with_dds2 = [&](std::vector<std::string> v) {
    v.insert(v.end(), dds2.begin(), dds2.end());
    return v;
  };
  const fs::path replayed = dir / "replayed.mcap";
  ChildProcess rec2(with_dds2({POMNET_EXE, "record", "--out", replayed.string(), "--quiet", "--topics",
                               "pomnet/detections"}),
                    (dir / "record2.log").string());
  ChildProcess server2(with_dds2({POMNET_FUSION_SERVER, "--room", kRoom}), (dir / "server2.log").string());
  ChildProcess replay(with_dds2({POMNET_EXE, "replay", live.string(), "--topics", "pomnet/silhouettes,pomnet/uwb",
                                 "--wait", "20", "--quiet"}),
                      (dir / "replay.log").string());
  const auto replay_code = replay.wait_for_exit(120s);
  EXPECT_TRUE(replay_code && *replay_code == 0) << replay.log();
  std::this_thread::sleep_for(1500ms);  // the last sets and their recording
  ASSERT_EQ(server2.stop(10s), 0) << server2.log();
  ASSERT_EQ(rec2.stop(10s), 0) << rec2.log();
  auto file2 = mcap::read_file(replayed.string());
  ASSERT_TRUE(file2.ok()) << file2.error();
  std::map<std::int64_t, std::vector<Row>> replayed_sets;
  for (const auto& m : file2->messages) {
    pomnet::Detections d;
    ASSERT_TRUE(record::from_cdr(m.data, d));
    auto& rows = replayed_sets[d.set_time_ns()];
    for (const auto& det : d.detections()) rows.push_back({det.x(), det.y()});
  }
  expect_live_sets_found(live_sets, live_cameras, replayed_sets, "replayed into a fresh server");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pomnet
