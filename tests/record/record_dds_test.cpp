// The real `pomnet record` / `pomnet info` executables over real DDS on a
// unique domain with the loopback profile: what is published comes back from
// the file byte for byte; kill -9 leaves a recoverable file; a corrupt file
// gives info a clear error.
#include <gtest/gtest.h>
#include <pthread.h>
#include <pty.h>
#include <sys/wait.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <mutex>
#include <cstring>
#include <csignal>
#include <cerrno>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "pomnet/child_process.hpp"
#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/partition.hpp"
#include "pomnet/mcap/mcap.hpp"
#include "pomnet/record/record_common.hpp"
#include "../support/test_domain.hpp"

namespace pomnet {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kProfile = std::string(POMNET_SOURCE_DIR) + "/deploy/profiles/loopback.xml";

using pomnet::test::unique_domain;

fs::path temp_dir(const std::string& name) {
  fs::path d = fs::path(POMNET_BINARY_DIR) / "tests" / "record" / "tmp" / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

pomnet::Silhouette make_silhouette(std::uint64_t i) {
  pomnet::Silhouette s;
  s.room("lab");
  s.camera("cam" + std::to_string(i % 3));
  s.schema_version(1);
  s.capture_time_ns(1'700'000'000'000'000'000LL + static_cast<std::int64_t>(i) * 40'000'000LL);
  s.frame_number(i);
  s.width(160);
  s.height(120);
  std::vector<std::uint8_t> mask(20 + i % 17);
  for (std::size_t k = 0; k < mask.size(); ++k) mask[k] = static_cast<std::uint8_t>(k * 7 + i);
  s.mask(mask);
  return s;
}

pomnet::UwbReading make_uwb(std::uint64_t i) {
  pomnet::UwbReading u;
  u.room("lab");
  u.tag(std::to_string(1000 + i % 4));
  u.schema_version(1);
  u.capture_time_ns(1'700'000'000'000'000'000LL + static_cast<std::int64_t>(i) * 10'000'000LL);
  u.x(1.0 + 0.01 * static_cast<double>(i));
  u.y(2.0);
  u.z(1.5);
  u.sigma(0.1);
  u.quality(0.5f);
  u.person("p" + std::to_string(i % 4));
  return u;
}

std::vector<std::string> recorder_args(const fs::path& out, int domain, std::vector<std::string> extra = {}) {
  std::vector<std::string> a{POMNET_EXE, "record", "--out", out.string(), "--domain", std::to_string(domain),
                             "--profile", kProfile, "--quiet", "--topics", "pomnet/silhouettes,pomnet/uwb"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// Publishes n silhouettes and n uwb readings once the recorder has matched.
void publish(int domain, int n) {
  dds::ParticipantOptions po;
  po.domain_id = domain;
  po.profile_file = kProfile;
  dds::Participant participant(po);
  dds::WriterOptions wo;
  wo.partitions = {dds::partition_for_room("lab")};
  dds::Writer<pomnet::Silhouette> sil(participant, wo);
  dds::Writer<pomnet::UwbReading> uwb(participant, wo);
  ASSERT_TRUE(sil.wait_for_matched(1, 20s)) << "recorder did not match silhouettes";
  ASSERT_TRUE(uwb.wait_for_matched(1, 20s)) << "recorder did not match uwb";
  std::this_thread::sleep_for(500ms);  // the first volatile samples after a match can be lost
  for (int i = 0; i < n; ++i) {
    ASSERT_TRUE(sil.write(make_silhouette(static_cast<std::uint64_t>(i))));
    ASSERT_TRUE(uwb.write(make_uwb(static_cast<std::uint64_t>(i))));
    std::this_thread::sleep_for(2ms);
  }
  std::this_thread::sleep_for(500ms);
}

// Checks every message decodes and equals what was published; returns counts.
std::pair<int, int> check_messages(const mcap::File& f) {
  int n_sil = 0, n_uwb = 0;
  for (const auto& m : f.messages) {
    const auto& ch = f.channels.at(m.channel_id);
    const auto& schema = f.schemas.at(ch.schema_id);
    EXPECT_EQ(schema.encoding, "omgidl");
    EXPECT_EQ(ch.message_encoding, "cdr");
    EXPECT_EQ(ch.metadata.at("room"), "lab");
    EXPECT_EQ(ch.metadata.at("partition"), "pomnet.room.lab");
    EXPECT_EQ(ch.metadata.at("qos"), "sensor-stream");
    if (ch.topic == "pomnet/silhouettes") {
      EXPECT_EQ(schema.name, "pomnet::Silhouette");
      EXPECT_NE(schema.data.find("struct Silhouette"), std::string::npos);
      pomnet::Silhouette s;
      EXPECT_TRUE(record::from_cdr(m.data, s));
      EXPECT_EQ(s, make_silhouette(s.frame_number()));
      EXPECT_EQ(m.data, record::to_cdr(make_silhouette(s.frame_number())));
      EXPECT_EQ(m.publish_time, static_cast<std::uint64_t>(s.capture_time_ns()));
      ++n_sil;
    } else {
      EXPECT_EQ(ch.topic, "pomnet/uwb");
      pomnet::UwbReading u;
      EXPECT_TRUE(record::from_cdr(m.data, u));
      const auto i = static_cast<std::uint64_t>((u.capture_time_ns() - 1'700'000'000'000'000'000LL) / 10'000'000LL);
      EXPECT_EQ(u, make_uwb(i));
      ++n_uwb;
    }
  }
  return {n_sil, n_uwb};
}

TEST(RecordDds, PublishedSamplesComeBackFromTheFile) {
  const auto dir = temp_dir("roundtrip");
  const int domain = unique_domain(1);
  const fs::path out = dir / "rt.mcap";
  ChildProcess rec(recorder_args(out, domain, {"--compression", "lz4"}), (dir / "record.log").string());
  ASSERT_TRUE(rec.started());
  constexpr int kN = 100;
  publish(domain, kN);
  const auto code = rec.stop(10s);
  ASSERT_TRUE(code.has_value()) << rec.log();
  EXPECT_EQ(*code, 0) << rec.log();
  EXPECT_NE(rec.log().find("dropped (queue full) 0"), std::string::npos) << rec.log();
  auto f = mcap::read_file(out.string());
  ASSERT_TRUE(f.ok()) << f.error();
  EXPECT_TRUE(f->has_summary);
  EXPECT_FALSE(f->recovered);
  const auto [n_sil, n_uwb] = check_messages(*f);
  EXPECT_EQ(n_sil, kN);
  EXPECT_EQ(n_uwb, kN);
  EXPECT_EQ(f->chunk_compressions.count("lz4"), 1u);
  // Copy for the independent (Node) reader test.
  fs::copy_file(out, fs::path(POMNET_BINARY_DIR) / "tests" / "record" / "roundtrip.mcap",
                fs::copy_options::overwrite_existing);

  // info on the good file.
  ChildProcess info({POMNET_EXE, "info", out.string()}, (dir / "info.log").string());
  EXPECT_EQ(info.wait_for_exit(30s), 0) << info.log();
  EXPECT_NE(info.log().find("complete (summary present)"), std::string::npos) << info.log();
  EXPECT_NE(info.log().find("pomnet::Silhouette"), std::string::npos) << info.log();
}

TEST(RecordDds, KilledRecorderLeavesARecoverableFile) {
  const auto dir = temp_dir("killed");
  const int domain = unique_domain(2);
  const fs::path out = dir / "killed.mcap";
  ChildProcess rec(recorder_args(out, domain, {"--chunk-size", "1"}), (dir / "record.log").string());
  ASSERT_TRUE(rec.started());
  publish(domain, 200);
  std::this_thread::sleep_for(300ms);
  rec.signal(SIGKILL);
  EXPECT_EQ(rec.wait_for_exit(10s), 128 + SIGKILL);
  auto f = mcap::read_file(out.string());
  ASSERT_TRUE(f.ok()) << f.error();
  EXPECT_FALSE(f->has_summary);
  EXPECT_TRUE(f->recovered);
  const auto [n_sil, n_uwb] = check_messages(*f);
  EXPECT_GT(n_sil + n_uwb, 300);  // 1 KiB chunks: all but the last few are on disk

  ChildProcess info({POMNET_EXE, "info", out.string()}, (dir / "info.log").string());
  EXPECT_EQ(info.wait_for_exit(30s), 0) << info.log();
  EXPECT_NE(info.log().find("recovered"), std::string::npos) << info.log();
}

// A recorder killed with SIGKILL (or a power cut) loses at most about
// --chunk-duration (default 1 s) of messages, even with chunks far larger
// than the recording; without the duration limit it loses the whole open
// chunk. Silhouettes are published every 10 ms for 3 s and the recorder is
// killed at once after the last.
TEST(RecordDds, KilledRecorderLosesAtMostTheChunkDuration) {
  const auto dir = temp_dir("killed-duration");
  constexpr int kN = 300;
  constexpr int kPerSecond = 100;
  auto record_and_kill = [&](const fs::path& out, int domain, std::vector<std::string> extra) {
    ChildProcess rec(recorder_args(out, domain, std::move(extra)), (dir / (out.stem().string() + ".log")).string());
    EXPECT_TRUE(rec.started());
    dds::ParticipantOptions po;
    po.domain_id = domain;
    po.profile_file = kProfile;
    dds::Participant participant(po);
    dds::WriterOptions wo;
    wo.partitions = {dds::partition_for_room("lab")};
    dds::Writer<pomnet::Silhouette> sil(participant, wo);
    EXPECT_TRUE(sil.wait_for_matched(1, 20s)) << "recorder did not match silhouettes";
    std::this_thread::sleep_for(500ms);  // the first volatile samples after a match can be lost
    auto next = std::chrono::steady_clock::now();
    for (int i = 0; i < kN; ++i) {
      EXPECT_TRUE(sil.write(make_silhouette(static_cast<std::uint64_t>(i))));
      next += std::chrono::milliseconds(1000 / kPerSecond);
      std::this_thread::sleep_until(next);
    }
    rec.signal(SIGKILL);
    EXPECT_EQ(rec.wait_for_exit(10s), 128 + SIGKILL);
    auto f = mcap::read_file(out.string());
    EXPECT_TRUE(f.ok()) << f.error();
    std::set<std::uint64_t> frames;
    if (f.ok()) {
      for (const auto& m : f->messages) {
        pomnet::Silhouette s;
        if (record::from_cdr(m.data, s)) frames.insert(s.frame_number());
      }
    }
    return frames;
  };
  const auto kept = record_and_kill(dir / "bounded.mcap", unique_domain(8), {});
  // Every frame older than 1 s (plus 10 % for the writer's 50 ms poll and
  // the kill itself) before the kill is on disk.
  const int lost_at_most = kPerSecond * 11 / 10;
  for (int i = 0; i < kN - lost_at_most; ++i) EXPECT_TRUE(kept.count(static_cast<std::uint64_t>(i))) << "frame " << i << " lost";
  std::printf("default --chunk-duration 1: %zu of %d frames on disk after SIGKILL\n", kept.size(), kN);
  // Without the duration, the 4 MB chunk never closes: everything is lost.
  const auto unbounded = record_and_kill(dir / "unbounded.mcap", unique_domain(9), {"--chunk-duration", "0"});
  EXPECT_LT(unbounded.size(), static_cast<std::size_t>(kN - lost_at_most)) << "the test would not see the loss";
  std::printf("--chunk-duration 0: %zu of %d frames on disk after SIGKILL\n", unbounded.size(), kN);
}

TEST(RecordDds, InfoOnCorruptFilesFailsWithAMessage) {
  const auto dir = temp_dir("corrupt");
  {
    std::ofstream junk(dir / "junk.mcap", std::ios::binary);
    junk << "this is not an mcap file at all";
  }
  ChildProcess info({POMNET_EXE, "info", (dir / "junk.mcap").string()}, (dir / "info.log").string());
  EXPECT_EQ(info.wait_for_exit(30s), 1) << info.log();
  EXPECT_NE(info.log().find("not an MCAP file"), std::string::npos) << info.log();

  // A complete file with one flipped byte inside a chunk.
  mcap::BufferSink sink;
  mcap::WriterOptions wo;
  wo.compression = mcap::Compression::kNone;
  mcap::Writer w(sink, wo);
  const auto c = w.add_channel(mcap::Channel{0, 0, "t", "cdr", {}});
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(w.write(mcap::Message{c, 0, static_cast<std::uint64_t>(i), 0, "payload"}).ok());
  ASSERT_TRUE(w.close().ok());
  auto bytes = sink.data();
  bytes[200] ^= 0xFF;
  {
    std::ofstream f(dir / "flipped.mcap", std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
  ChildProcess info2({POMNET_EXE, "info", (dir / "flipped.mcap").string()}, (dir / "info2.log").string());
  EXPECT_EQ(info2.wait_for_exit(30s), 1) << info2.log();
  EXPECT_NE(info2.log().find("CRC mismatch"), std::string::npos) << info2.log();

  ChildProcess missing({POMNET_EXE, "info", (dir / "missing.mcap").string()}, (dir / "info3.log").string());
  EXPECT_EQ(missing.wait_for_exit(30s), 1) << missing.log();
  EXPECT_NE(missing.log().find("cannot open"), std::string::npos) << missing.log();
}

// Whether this process may run a thread at SCHED_FIFO (root with
// CAP_SYS_NICE, or an rtprio limit); this thread is put back as it was.
bool realtime_permitted() {
  int policy = 0;
  sched_param old{};
  if (pthread_getschedparam(pthread_self(), &policy, &old) != 0) return false;
  sched_param rt{};
  rt.sched_priority = 10;
  if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &rt) != 0) return false;
  pthread_setschedparam(pthread_self(), policy, &old);
  return true;
}

TEST(RecordDds, RecordReplayRecordGivesTheSameMessages) {
  const auto dir = temp_dir("replay");
  const int domain_a = unique_domain(4), domain_b = unique_domain(5);
  const fs::path a = dir / "a.mcap", b = dir / "b.mcap";
  {
    ChildProcess rec(recorder_args(a, domain_a), (dir / "record_a.log").string());
    publish(domain_a, 60);
    ASSERT_EQ(rec.stop(10s), 0) << rec.log();
  }
  // record -> info -> replay -> record: info reads the file as it is and
  // counts what replay then sends.
  ChildProcess info({POMNET_EXE, "info", a.string()}, (dir / "info.log").string());
  ASSERT_EQ(info.wait_for_exit(30s), 0) << info.log();
  EXPECT_NE(info.log().find("complete (summary present)"), std::string::npos) << info.log();
  EXPECT_NE(info.log().find("120"), std::string::npos) << info.log();
  ChildProcess rec_b(recorder_args(b, domain_b), (dir / "record_b.log").string());
  std::vector<std::string> replay_args = {POMNET_EXE, "replay", a.string(), "--domain", std::to_string(domain_b),
                                          "--profile", kProfile, "--wait", "20", "--rate", "2", "--quiet"};
  // The SCHED_FIFO pacing path too, where this machine permits it.
  if (realtime_permitted()) replay_args.push_back("--realtime");
  ChildProcess replay(replay_args, (dir / "replay.log").string());
  EXPECT_EQ(replay.wait_for_exit(60s), 0) << replay.log();
  EXPECT_NE(replay.log().find("published 120, failed 0"), std::string::npos) << replay.log();
  std::this_thread::sleep_for(300ms);
  ASSERT_EQ(rec_b.stop(10s), 0) << rec_b.log();
  auto fa = mcap::read_file(a.string());
  auto fb = mcap::read_file(b.string());
  ASSERT_TRUE(fa.ok()) << fa.error();
  ASSERT_TRUE(fb.ok()) << fb.error();
  auto payloads = [](const mcap::File& f) {
    std::vector<std::pair<std::string, std::string>> v;
    for (const auto& m : f.messages) v.emplace_back(f.channels.at(m.channel_id).topic, m.data);
    std::sort(v.begin(), v.end());
    return v;
  };
  EXPECT_EQ(fa->messages.size(), 120u);
  EXPECT_EQ(payloads(*fa), payloads(*fb));
  // Original spacing kept (at rate 2: half): log-time span of b about half of a's.
  const double span_a = (fa->statistics.message_end_time - fa->statistics.message_start_time) * 1e-9;
  const double span_b = (fb->statistics.message_end_time - fb->statistics.message_start_time) * 1e-9;
  EXPECT_NEAR(span_b, span_a / 2, 0.05 + span_a * 0.1) << span_a << " " << span_b;
}

// The keys of a real terminal: replay started --paused under a pseudo-
// terminal publishes nothing until `s` steps one message at a time, and `q`
// quits (exit 0, its summary counting the three steps).
TEST(RecordDds, ReplayIsDrivenFromTheKeyboardOfATerminal) {
  const auto dir = temp_dir("keys");
  const int domain_a = unique_domain(6), domain_b = unique_domain(7);
  const fs::path a = dir / "a.mcap", b = dir / "b.mcap";
  {
    ChildProcess rec(recorder_args(a, domain_a), (dir / "record_a.log").string());
    publish(domain_a, 10);
    ASSERT_EQ(rec.stop(10s), 0) << rec.log();
  }
  ChildProcess rec_b(recorder_args(b, domain_b), (dir / "record_b.log").string());
  int master = -1;
  const pid_t pid = forkpty(&master, nullptr, nullptr, nullptr);
  ASSERT_GE(pid, 0) << "forkpty: " << std::strerror(errno);
  if (pid == 0) {
    const std::string domain = std::to_string(domain_b);
    execl(POMNET_EXE, POMNET_EXE, "replay", a.c_str(), "--paused", "--wait", "20", "--domain", domain.c_str(),
          "--profile", kProfile.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  std::string screen;  // everything replay wrote to its terminal
  std::mutex screen_mutex;
  std::thread drain([&] {
    char buf[512];
    ssize_t n = 0;
    while ((n = ::read(master, buf, sizeof buf)) > 0) {
      std::lock_guard lock(screen_mutex);
      screen.append(buf, static_cast<std::size_t>(n));
    }
  });
  auto screen_has = [&](const std::string& text) {
    std::lock_guard lock(screen_mutex);
    return screen.find(text) != std::string::npos;
  };
  auto wait_for = [&](const std::string& text, std::chrono::seconds limit) {
    const auto until = std::chrono::steady_clock::now() + limit;
    while (!screen_has(text) && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(50ms);
    return screen_has(text);
  };
  EXPECT_TRUE(wait_for("paused", 30s)) << screen;
  std::this_thread::sleep_for(1s);  // paused: nothing goes out meanwhile
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(::write(master, "s", 1), 1);
    std::this_thread::sleep_for(300ms);
  }
  EXPECT_EQ(::write(master, "q", 1), 1);  // EXPECT: the drain thread must be joined below
  int status = 0;
  const auto until = std::chrono::steady_clock::now() + 30s;
  pid_t done = 0;
  while ((done = ::waitpid(pid, &status, WNOHANG)) == 0 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(50ms);
  if (done == 0) ::kill(pid, SIGKILL), ::waitpid(pid, &status, 0);
  drain.join();
  ::close(master);
  EXPECT_EQ(done, pid) << "replay did not quit on q\n" << screen;
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << screen;
  EXPECT_TRUE(screen_has("published 3, failed 0")) << screen;
  std::this_thread::sleep_for(300ms);
  ASSERT_EQ(rec_b.stop(10s), 0) << rec_b.log();
  auto fb = mcap::read_file(b.string());
  ASSERT_TRUE(fb.ok()) << fb.error();
  EXPECT_EQ(fb->messages.size(), 3u);
}

TEST(RecordDds, FullDiskIsAClearError) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const auto dir = temp_dir("full");
  ChildProcess rec(recorder_args("/dev/full", unique_domain(3)), (dir / "record.log").string());
  EXPECT_EQ(rec.wait_for_exit(30s), 1) << rec.log();
  EXPECT_NE(rec.log().find("No space left on device"), std::string::npos) << rec.log();
}

TEST(RecordDds, BadOptionsAreRefused) {
  const auto dir = temp_dir("badopts");
  ChildProcess a({POMNET_EXE, "record", "--compression", "gzip"}, (dir / "a.log").string());
  EXPECT_EQ(a.wait_for_exit(30s), 2);
  EXPECT_NE(a.log().find("--compression"), std::string::npos) << a.log();
  ChildProcess b({POMNET_EXE, "record", "--topics", "pomnet/nope"}, (dir / "b.log").string());
  EXPECT_EQ(b.wait_for_exit(30s), 2);
  EXPECT_NE(b.log().find("unknown topic"), std::string::npos) << b.log();
  ChildProcess c({POMNET_EXE, "replay"}, (dir / "c.log").string());
  EXPECT_EQ(c.wait_for_exit(30s), 2);
  EXPECT_NE(c.log().find("no file given"), std::string::npos) << c.log();
}

}  // namespace
}  // namespace pomnet
