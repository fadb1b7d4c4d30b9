#pragma once
// Helpers shared by the deployment tests: temporary files, site profiles
// rewritten for this host, the command lines of the real processes (fusion
// server, room publisher, doctor), the test's own participant, and a
// Detections collector that keeps each sample's arrival time.
//
// The process paths come from the test's compile definitions
// (POMNET_FUSION_SERVER, POMNET_ROOM_PUBLISHER, POMNET_TOOL); a test that
// uses one of the helpers below defines it in tests/deploy/CMakeLists.txt.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#ifdef POMNET_DEPLOY_TEST_DDS
#include "Detections.h"
#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/partition.hpp"
#endif

namespace pomnet::deploy_test {

inline const std::string kTestRoomFile = POMNET_SOURCE_DIR "/tests/data/test-room.textproto";
inline const std::string kLoopbackProfile = POMNET_SOURCE_DIR "/deploy/profiles/loopback.xml";

// The system clock in UTC ns: comparable across the namespaces of one host.
inline std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("pomnet-deploy-" + std::to_string(::getpid()) + "-" + name))
      .string();
}

inline std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = temp_path(name);
  std::ofstream(path) << text;
  return path;
}

// The example site's addresses (192.168.10.x) become 127.0.0.1, and the
// discovery server ports 11811/11812 become port/port+1, so the deploy
// profiles run unchanged otherwise on this one host.
inline std::string profile_for_this_host(const std::string& source_path, int ds_port = 11811) {
  std::string text = read_text(source_path);
  text = std::regex_replace(text, std::regex(R"(192\.168\.10\.[0-9]+)"), "127.0.0.1");
  text = std::regex_replace(text, std::regex("<port>11811</port>"), "<port>" + std::to_string(ds_port) + "</port>");
  text = std::regex_replace(text, std::regex("<port>11812</port>"),
                            "<port>" + std::to_string(ds_port + 1) + "</port>");
  return text;
}

// The DDS options every pomnet process takes.
inline std::vector<std::string> dds_args(const std::string& profile, int domain) {
  return {"--profile", profile, "--domain", std::to_string(domain)};
}

inline std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// One Detections sample as a sink saw it (arrival on the system clock, UTC ns).
struct SetArrival {
  std::int64_t at_ns = 0;
  std::uint64_t set_number = 0;
  std::int64_t set_time_ns = 0;
  std::string cameras;  // cameras_used, comma-separated
};

// The lines "det <at_ns> <set_number> <set_time_ns> <cameras>" of deploy_detections_sink.
inline std::vector<SetArrival> parse_sink_log(const std::string& text) {
  std::vector<SetArrival> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::istringstream l(line);
    std::string word;
    SetArrival a;
    if (l >> word && word == "det" && l >> a.at_ns >> a.set_number >> a.set_time_ns >> a.cameras)
      out.push_back(a);
  }
  return out;
}

// A primary and a standby fusion server on one room; the primary was killed
// at kill_ns. Each server numbers its sets from 0 and the standby started
// well after the primary, so the first set_number that goes down marks the
// standby's first set.
struct TakeOver {
  std::size_t from_primary = 0;  // sets before the standby's first
  std::size_t from_standby = 0;
  double gap_s = -1;             // kill to the standby's first set; -1: none came
  std::vector<std::string> problems;  // duplicates, disorder, standby seen early
};

inline TakeOver analyse_take_over(const std::vector<SetArrival>& sets, std::int64_t kill_ns) {
  TakeOver t;
  std::vector<std::int64_t> times;
  std::size_t i = 0;
  for (; i < sets.size(); ++i)
    if (i > 0 && sets[i].set_number <= sets[i - 1].set_number) break;
  t.from_primary = i;
  t.from_standby = sets.size() - i;
  if (i < sets.size()) {
    t.gap_s = static_cast<double>(sets[i].at_ns - kill_ns) / 1e9;
    if (sets[i].at_ns < kill_ns)
      t.problems.push_back("set " + std::to_string(i) + " came from the standby while the primary lived");
  }
  for (std::size_t k = i + 1; k < sets.size(); ++k)
    if (sets[k].set_number <= sets[k - 1].set_number)
      t.problems.push_back("standby set " + std::to_string(sets[k].set_number) + " repeated or out of order");
  for (const auto& s : sets) times.push_back(s.set_time_ns);
  std::sort(times.begin(), times.end());
  for (std::size_t k = 1; k < times.size(); ++k)
    if (times[k] == times[k - 1]) t.problems.push_back("set time " + std::to_string(times[k]) + " seen twice");
  return t;
}

// A node's clock offset (ms) and warning flag in `pomnet doctor --json`
// output; nullopt when the node or its offset is not there.
struct DoctorClock {
  double offset_ms = 0;
  bool warning = false;
};
inline std::optional<DoctorClock> doctor_clock(const std::string& json, const std::string& node) {
  std::smatch m;
  const std::regex re("\\{\"node\":\"" + node + "\"[^}]*\"clock_offset_ms\":([-0-9.e+]+),\"clock_warning\":(true|false)");
  if (!std::regex_search(json, m, re)) return std::nullopt;
  return DoctorClock{std::stod(m[1]), m[2] == "true"};
}

#ifdef POMNET_FUSION_SERVER
// pomnet-fusion-server serving room_files; `extra` (e.g. --ownership-strength 50) appended.
inline std::vector<std::string> fusion_server_args(const std::vector<std::string>& room_files,
                                                   const std::string& profile, int domain,
                                                   const std::vector<std::string>& extra = {}) {
  std::vector<std::string> argv{POMNET_FUSION_SERVER};
  for (const auto& f : room_files) argv = concat(argv, {"--room", f});
  return concat(concat(argv, dds_args(profile, domain)), extra);
}
#endif

#ifdef POMNET_ROOM_PUBLISHER
// deploy_room_publisher: a person at the default place (or `extra` --x/--y,
// --cameras a,b, --no-uwb) for `seconds`.
inline std::vector<std::string> room_publisher_args(const std::string& room_file, double seconds,
                                                    const std::string& profile, int domain,
                                                    const std::vector<std::string>& extra = {}) {
  std::ostringstream s;
  s << seconds;
  return concat(concat({POMNET_ROOM_PUBLISHER, "--room", room_file, "--seconds", s.str()}, dds_args(profile, domain)),
                extra);
}
#endif

#ifdef POMNET_TOOL
// pomnet doctor listening `seconds`, expecting the cameras of room_files.
inline std::vector<std::string> doctor_args(double seconds, const std::vector<std::string>& room_files,
                                            const std::string& profile, int domain,
                                            const std::vector<std::string>& extra = {}) {
  std::ostringstream s;
  s << seconds;
  std::vector<std::string> argv{POMNET_TOOL, "doctor", "--duration", s.str()};
  for (const auto& f : room_files) argv = concat(argv, {"--room", f});
  return concat(concat(argv, dds_args(profile, domain)), extra);
}
#endif

#ifdef POMNET_DEPLOY_TEST_DDS
// The test's own participant, named "test".
inline dds::ParticipantOptions test_participant(int domain, const std::string& profile = kLoopbackProfile) {
  return dds::ParticipantOptions{.domain_id = domain, .profile_file = profile, .profile_name = {}, .name = "test"};
}

// Every Detections sample of one room's partition, with its arrival time.
class DetectionsLog {
 public:
  struct Arrival {
    std::int64_t at_ns;  // system clock, UTC ns
    pomnet::Detections sample;
  };
  DetectionsLog(dds::Participant& participant, const std::string& room)
      : reader_(participant, {.partitions = {dds::partition_for_room(room)}, .qos = {}},
                [this](const pomnet::Detections& d) {
                  const std::int64_t now = now_ns();
                  std::lock_guard lock(mutex_);
                  arrivals_.push_back({now, d});
                }) {}
  std::vector<Arrival> arrivals() const {
    std::lock_guard lock(mutex_);
    return arrivals_;
  }
  std::vector<SetArrival> sets() const {
    std::vector<SetArrival> out;
    for (const auto& a : arrivals()) {
      std::string cams;
      for (const auto& c : a.sample.cameras_used()) cams += (cams.empty() ? "" : ",") + c;
      out.push_back({a.at_ns, a.sample.set_number(), a.sample.set_time_ns(), cams.empty() ? "-" : cams});
    }
    return out;
  }
  std::size_t size() const {
    std::lock_guard lock(mutex_);
    return arrivals_.size();
  }
  // Polls until at least n samples arrived; false after timeout.
  bool wait_for(std::size_t n, std::chrono::milliseconds timeout) const {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (size() < n) {
      if (std::chrono::steady_clock::now() >= until) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return true;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<Arrival> arrivals_;
  dds::Reader<pomnet::Detections> reader_;  // last: goes first, before what its callback uses
};
#endif

}  // namespace pomnet::deploy_test
