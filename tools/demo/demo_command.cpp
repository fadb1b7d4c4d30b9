// pomnet dds-check: the small DDS check (first the demo of the Foundation issue). For each of the
// five topic types, a publishing and a subscribing participant in this
// process talk over DDS; each sample is written until it arrives (a match
// does not mean the reader is ready, FASTDDS-NOTES.md). Prints what flowed
// and exits 0 when every sample arrived.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <spdlog/spdlog.h>

#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/log_level_option.hpp"
#include "pomnet/dds/logging.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/participant_options.hpp"
#include "pomnet/dds/partition.hpp"
#include "pomnet/dds/status_reporter.hpp"
#include "pomnet/dds/topics.hpp"
#include "pomnet/tools/commands.hpp"

namespace pomnet::tools {
namespace {

using namespace std::chrono_literals;

constexpr const char* kDescription =
    "For each topic type (Silhouette, UwbReading, OccupancyMap, Detections,\n"
    "NodeStatus) start a publishing and a subscribing DDS participant in this\n"
    "process, publish a few samples, and print per topic how many were written,\n"
    "received and how many bytes flowed.";

constexpr const char* kNotes =
    "Samples travel in the partition of a room named demo-<pid>, so a demo never\n"
    "mixes with another one or with a real room on the same domain.\n"
    "pomnet dds-check in particular: exit 1 when some sample did not arrive;\n"
    "3 when the DDS setup failed.";

// A 160x120 mask with one 20x60 person, as row-major alternating runs
// starting with background, each run length a little-endian base-128 varint.
std::vector<unsigned char> demo_mask(int shift) {
  std::vector<unsigned char> out;
  auto varint = [&](unsigned v) {
    while (v >= 0x80) {
      out.push_back(static_cast<unsigned char>(v | 0x80));
      v >>= 7;
    }
    out.push_back(static_cast<unsigned char>(v));
  };
  const unsigned w = 160, x0 = 40 + static_cast<unsigned>(shift), y0 = 40, pw = 20, ph = 60;
  varint(y0 * w + x0);
  for (unsigned r = 0; r < ph; ++r) {
    varint(pw);
    varint(r + 1 < ph ? w - pw : (120 - y0 - ph) * w + (w - x0 - pw));
  }
  return out;
}

// Sample i of each type and the id that tells samples apart at the reader.
pomnet::Silhouette make(const pomnet::Silhouette*, const std::string& room, int i) {
  pomnet::Silhouette s;
  s.room(room);
  s.camera("cam0");
  s.schema_version(1);
  s.capture_time_ns(1'700'000'000'000'000'000 + i * 40 * kNsPerMs);
  s.frame_number(static_cast<unsigned long long>(i));
  s.width(160);
  s.height(120);
  s.mask(demo_mask(i));
  return s;
}
std::uint64_t id(const pomnet::Silhouette& s) { return s.frame_number(); }

pomnet::UwbReading make(const pomnet::UwbReading*, const std::string& room, int i) {
  pomnet::UwbReading s;
  s.room(room);
  s.tag("100");
  s.schema_version(1);
  s.capture_time_ns(1'700'000'000'000'000'000 + i * 100 * kNsPerMs);
  s.x(1.0 + 0.1 * i);
  s.y(2.0);
  s.z(1.2);
  s.sigma(0.15);
  s.quality(1.0f);
  s.person("alice");
  return s;
}
std::uint64_t id(const pomnet::UwbReading& s) { return static_cast<std::uint64_t>(s.capture_time_ns()); }

pomnet::OccupancyMap make(const pomnet::OccupancyMap*, const std::string& room, int i) {
  pomnet::OccupancyMap s;
  s.room(room);
  s.schema_version(1);
  s.set_time_ns(1'700'000'000'000'000'000 + i * 40 * kNsPerMs);
  s.set_number(static_cast<unsigned long long>(i));
  s.cells_x(36);
  s.cells_y(35);
  s.origin_x(0.1);
  s.origin_y(0.1);
  s.cell_size(0.2);
  std::vector<float> p(36 * 35, 0.01f);
  p[static_cast<std::size_t>(17 * 36 + i)] = 0.95f;
  s.probability(std::move(p));
  s.iterations(20);
  s.converged(true);
  s.cameras_used({"cam0", "cam1", "cam2", "cam3"});
  s.tags_used({"100"});
  return s;
}
std::uint64_t id(const pomnet::OccupancyMap& s) { return s.set_number(); }

pomnet::Detections make(const pomnet::Detections*, const std::string& room, int i) {
  pomnet::Detections s;
  s.room(room);
  s.schema_version(1);
  s.set_time_ns(1'700'000'000'000'000'000 + i * 40 * kNsPerMs);
  s.set_number(static_cast<unsigned long long>(i));
  pomnet::Detection d;
  d.x(0.1 + 0.2 * i);
  d.y(3.5);
  d.probability(0.95f);
  d.mass(1.0f);
  d.cell(static_cast<unsigned>(17 * 36 + i));
  d.tag("100");
  d.person("alice");
  s.detections({d});
  s.latency_ns(15 * kNsPerMs);
  s.cameras_used({"cam0", "cam1", "cam2", "cam3"});
  return s;
}
std::uint64_t id(const pomnet::Detections& s) { return s.set_number(); }

pomnet::Tracks make(const pomnet::Tracks*, const std::string& room, int i) {
  pomnet::Tracks s;
  s.room(room);
  s.schema_version(1);
  s.set_time_ns(1'700'000'000'000'000'000 + i * 40 * kNsPerMs);
  s.set_number(static_cast<unsigned long long>(i));
  pomnet::Track t;
  t.id(7);
  t.tag("100");
  t.tag_confidence(0.9f);
  t.person("alice");
  t.x(0.1 + 0.2 * i);
  t.y(3.5);
  t.vx(0.2 / 0.04);
  t.vy(0);
  t.state(1);
  t.age_s(0.04f * static_cast<float>(i));
  t.since_seen_s(0);
  s.tracks({t});
  s.latency_ns(15 * kNsPerMs);
  return s;
}
std::uint64_t id(const pomnet::Tracks& s) { return s.set_number(); }

pomnet::NodeStatus make(const pomnet::NodeStatus*, const std::string& room, int i) {
  dds::StatusSnapshot snap;
  snap.counters = {{"samples_out", static_cast<std::uint64_t>(i)}};
  snap.state = "running";
  dds::StatusReporterOptions o;
  o.node = "demo/" + room;
  o.kind = "demo";
  o.room = room;
  return dds::build_node_status(o, snap, SystemClock::instance().now_ns(), i, 1.0);
}
std::uint64_t id(const pomnet::NodeStatus& s) { return s.counters().at(0).value(); }

class Channel {
 public:
  virtual ~Channel() = default;
  virtual bool matched() const = 0;
  virtual void write_missing() = 0;  // (re)writes every sample not yet received
  virtual bool done() const = 0;
  virtual void print() const = 0;
};

template <typename T>
class TopicChannel final : public Channel {
 public:
  TopicChannel(const dds::ParticipantOptions& base, const std::string& room, int samples)
      : room_(room),
        samples_(samples),
        pub_(named(base, "pub")),
        sub_(named(base, "sub")),
        reader_(sub_, {.partitions = dds::partitions_for_rooms({room}), .qos = std::nullopt},
                [this](const T& s) {
                  std::lock_guard lock(mutex_);
                  if (s.room() == room_) received_.insert(id(s));
                }),
        writer_(pub_, {.partitions = {dds::partition_for_room(room)}, .qos = std::nullopt}) {}

  bool matched() const override { return writer_.matched() >= 1; }
  void write_missing() override {
    for (int i = 0; i < samples_; ++i) {
      const T s = make(static_cast<const T*>(nullptr), room_, i);
      bool have = false;
      {
        std::lock_guard lock(mutex_);
        have = received_.count(id(s)) != 0;
      }
      if (!have) writer_.write(s);
    }
  }
  bool done() const override {
    std::lock_guard lock(mutex_);
    return received_.size() >= static_cast<std::size_t>(samples_);
  }
  void print() const override {
    std::size_t got = 0;
    {
      std::lock_guard lock(mutex_);
      got = received_.size();
    }
    std::printf("  %-20s %-22s %8d %8llu %8zu %10llu  %s\n", std::string(dds::TopicTraits<T>::topic).c_str(),
                std::string(dds::TopicTraits<T>::type_name).c_str(), samples_,
                static_cast<unsigned long long>(writer_.written()), got,
                static_cast<unsigned long long>(writer_.bytes()),
                got >= static_cast<std::size_t>(samples_) ? "ok" : "MISSING");
  }

 private:
  static dds::ParticipantOptions named(dds::ParticipantOptions o, const char* role) {
    o.name = "pomnet-demo-" + std::string(dds::TopicTraits<T>::type_name.substr(8)) + "-" + role;
    return o;
  }

  std::string room_;
  int samples_;
  dds::Participant pub_;
  dds::Participant sub_;
  mutable std::mutex mutex_;
  std::set<std::uint64_t> received_;
  dds::Reader<T> reader_;
  dds::Writer<T> writer_;
};

}  // namespace

int run_dds_check(int argc, char** argv) {
  dds::ParticipantOptions dds_options;
  long samples = 5, timeout_s = 20;
  spdlog::level::level_enum level = spdlog::level::warn;
  {
    CLI::App app{kDescription, "pomnet dds-check"};
    options::setup(app, "[options]", kNotes);
    app.add_option("--samples", samples, "samples per topic")->option_text("N")->check(options::whole(1, 1000));
    app.add_option("--timeout", timeout_s, "seconds to wait for everything to arrive")
        ->option_text("S")
        ->check(options::whole(1, 3600));
    dds::add_log_level_option(app, level);
    dds::add_participant_options(app, dds_options);
    if (const auto code = options::parse(app, argc, argv)) return *code;
  }
  dds::init_logging("pomnet-demo", level);

  const std::string room = "demo-" + std::to_string(::getpid());
  const int n = static_cast<int>(samples);
  std::vector<std::unique_ptr<Channel>> channels;
  const auto start = std::chrono::steady_clock::now();
  bool all = false;
  try {
    channels.push_back(std::make_unique<TopicChannel<pomnet::Silhouette>>(dds_options, room, n));
    channels.push_back(std::make_unique<TopicChannel<pomnet::UwbReading>>(dds_options, room, n));
    channels.push_back(std::make_unique<TopicChannel<pomnet::OccupancyMap>>(dds_options, room, n));
    channels.push_back(std::make_unique<TopicChannel<pomnet::Detections>>(dds_options, room, n));
    channels.push_back(std::make_unique<TopicChannel<pomnet::Tracks>>(dds_options, room, n));
    channels.push_back(std::make_unique<TopicChannel<pomnet::NodeStatus>>(dds_options, room, n));

    std::printf("pomnet dds-check: 6 topics x 2 participants on domain %d, partition %s, %d samples each\n",
                dds_options.domain_id, dds::partition_for_room(room).c_str(), n);
    const auto deadline = start + std::chrono::seconds(timeout_s);
    while (std::chrono::steady_clock::now() < deadline) {
      all = true;
      for (auto& c : channels) {
        if (c->done()) continue;
        all = false;
        if (c->matched()) c->write_missing();
      }
      if (all) break;
      std::this_thread::sleep_for(20ms);  // a real program, not a unit test: pace the resends
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pomnet dds-check: DDS setup failed: %s\n", e.what());
    return 3;
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("  %-20s %-22s %8s %8s %8s %10s\n", "topic", "type", "samples", "written", "received", "bytes");
  for (const auto& c : channels) c->print();
  std::printf("%s: %zu topics in %.2f s (written counts include resends until received)\n",
              all ? "OK, every sample arrived" : "FAILED, samples missing", channels.size(), secs);
  return all ? 0 : 1;
}

}  // namespace pomnet::tools
