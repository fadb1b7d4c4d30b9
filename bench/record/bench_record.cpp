// bench_record: sustained MCAP recording rate and replay timing accuracy.
//
// 1. Writer throughput: synthetic silhouettes (100 cameras, RLE-sized masks of
//    300..3000 random bytes < 64, 20,000 distinct) serialized to CDR with the generated PubSubType, as `pomnet
//    record` does, and written through pomnet::mcap into a file, per
//    compression. Prints messages/s and MB/s (CDR payload bytes).
// 2. Replay schedule accuracy: 2,500 silhouettes/s for a few seconds
//    published over DDS (loopback profile, one in-process reader) with the
//    absolute-deadline sleeps of `pomnet replay`; prints p50/p99/max of the
//    publish-time error against the schedule.
//
// 3. The real `pomnet record` over DDS, see bench_record_over_dds().
//
// 4. Streaming: a file much larger than a chunk (N silhouettes, zstd, 4 MiB
//    chunks) through the real `pomnet info` and `pomnet replay --rate 1000`;
//    prints each one's peak RSS (wait4 ru_maxrss) against the file size.
// 5. The real `pomnet replay` at 2,500 silhouettes/s for S seconds (a reader
//    in this process): its own publish-lateness p50/p99/max line; then the
//    same with --realtime (SCHED_FIFO pacing thread; needs root).
// Each section prints the machine's load average (/proc/loadavg) with it.
//
// usage: bench_record [--messages N] [--seconds S] [--dir DIR] [--replay-only]
#include <sys/resource.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <sstream>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "pomnet/child_process.hpp"
#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/partition.hpp"
#include "pomnet/mcap/mcap.hpp"
#include "pomnet/options/options.hpp"
#include "pomnet/record/record_common.hpp"

namespace {

using Clock = std::chrono::steady_clock;

std::vector<pomnet::Silhouette> make_silhouettes(int cameras) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> len(300, 3000);  // RLE masks of a 640x480 view with a few people
  std::vector<pomnet::Silhouette> v;
  for (int c = 0; c < cameras; ++c) {
    pomnet::Silhouette s;
    s.room("room" + std::to_string(c / 4));
    s.camera("cam" + std::to_string(c % 4));
    s.schema_version(1);
    s.width(640);
    s.height(480);
    std::vector<std::uint8_t> mask(static_cast<std::size_t>(len(rng)));
    for (auto& b : mask) b = static_cast<std::uint8_t>(rng() % 64);  // run lengths: compressible-ish
    s.mask(mask);
    v.push_back(std::move(s));
  }
  return v;
}

void bench_writer(int n, const std::string& dir) {
  auto sils = make_silhouettes(100);
  // Distinct masks (30 MB), so that compression sees no repeats within a chunk.
  std::mt19937 rng(11);
  std::vector<std::vector<std::uint8_t>> masks(20000);
  for (auto& m : masks) {
    m.resize(300 + rng() % 2700);
    for (auto& b : m) b = static_cast<std::uint8_t>(rng() % 64);
  }
  for (auto c : {pomnet::mcap::Compression::kNone, pomnet::mcap::Compression::kLz4, pomnet::mcap::Compression::kZstd}) {
    const std::string path = dir + "/bench_record_" + std::string(c == pomnet::mcap::Compression::kNone ? "none" : pomnet::mcap::compression_name(c)) + ".mcap";
    pomnet::mcap::FileSink sink;
    if (auto s = sink.open(path); !s.ok()) {
      std::fprintf(stderr, "%s\n", s.message.c_str());
      return;
    }
    pomnet::mcap::WriterOptions wo;
    wo.compression = c;
    pomnet::mcap::Writer w(sink, wo);
    const auto sid = w.add_schema(pomnet::mcap::Schema{0, "pomnet::Silhouette", "omgidl",
                                                       std::string(pomnet::record::idl_schema("pomnet::Silhouette"))});
    std::vector<std::uint16_t> ch;
    for (int r = 0; r < 25; ++r)
      ch.push_back(w.add_channel(pomnet::mcap::Channel{0, sid, "pomnet/silhouettes", "cdr", {{"room", "room" + std::to_string(r)}}}));
    std::uint64_t bytes = 0;
    const auto t0 = Clock::now();
    for (int i = 0; i < n; ++i) {
      auto& s = sils[static_cast<std::size_t>(i % 100)];
      s.frame_number(static_cast<std::uint64_t>(i / 100));
      s.mask(masks[static_cast<std::size_t>(i) % masks.size()]);
      s.capture_time_ns(1'700'000'000'000'000'000LL + (i / 100) * 40'000'000LL);
      const std::string cdr = pomnet::record::to_cdr(s);
      bytes += cdr.size();
      const auto t = static_cast<std::uint64_t>(s.capture_time_ns());
      if (auto st = w.write(ch[static_cast<std::size_t>((i % 100) / 4)], static_cast<std::uint32_t>(i), t + 1000, t,
                            reinterpret_cast<const std::uint8_t*>(cdr.data()), cdr.size());
          !st.ok()) {
        std::fprintf(stderr, "%s\n", st.message.c_str());
        return;
      }
    }
    if (auto st = w.close(); !st.ok()) std::fprintf(stderr, "%s\n", st.message.c_str());
    (void)sink.close();
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    const auto size = std::filesystem::file_size(path);
    std::printf("writer %-5s: %d silhouettes (avg %.0f B CDR) in %.3f s: %.0f msg/s, %.1f MB/s payload; file %.1f MB (%.0f%%)\n",
                c == pomnet::mcap::Compression::kNone ? "none" : std::string(pomnet::mcap::compression_name(c)).c_str(),
                n, static_cast<double>(bytes) / n, s, n / s, bytes / s / 1e6, size / 1e6, 100.0 * size / bytes);
    std::filesystem::remove(path);
  }
}

std::string loadavg() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return "load " + a + " " + b + " " + c;
}

struct Run {
  int code = -1;
  long max_rss_kb = 0;
  double seconds = 0;
  std::string output;
};

// Runs argv to the end, stdout+stderr to a file; peak RSS from wait4.
Run run(const std::vector<std::string>& args, const std::string& log) {
  Run r;
  const auto t0 = Clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    const int null = ::open("/dev/null", O_RDONLY);
    dup2(null, 0);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.max_rss_kb = ru.ru_maxrss;
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  r.output = ss.str();
  return r;
}

std::string last_line_with(const std::string& text, const std::string& what) {
  const auto at = text.rfind(what);
  if (at == std::string::npos) return "(no \"" + what + "\" line)";
  const auto start = text.rfind('\n', at);
  const auto end = text.find('\n', at);
  return text.substr(start == std::string::npos ? 0 : start + 1, end == std::string::npos ? std::string::npos : end - start - 1);
}

// A file of n silhouettes, 100 cameras at 25 fps, distinct masks; log times
// jittered by up to 4 ms as a recorder's would be.
void write_schedule_file(const std::string& path, int n, pomnet::mcap::Compression compression) {
  pomnet::mcap::FileSink sink;
  if (auto s = sink.open(path); !s.ok()) {
    std::fprintf(stderr, "%s\n", s.message.c_str());
    return;
  }
  pomnet::mcap::WriterOptions wo;
  wo.compression = compression;
  wo.library = "bench_record";
  pomnet::mcap::Writer w(sink, wo);
  const auto sid = w.add_schema(pomnet::mcap::Schema{0, "pomnet::Silhouette", "omgidl",
                                                     std::string(pomnet::record::idl_schema("pomnet::Silhouette"))});
  std::vector<std::uint16_t> ch;
  for (int r = 0; r < 25; ++r)
    ch.push_back(w.add_channel(pomnet::mcap::Channel{
        0, sid, "pomnet/silhouettes", "cdr",
        {{"room", "room" + std::to_string(r)}, {"partition", "pomnet.room.room" + std::to_string(r)}}}));
  auto sils = make_silhouettes(100);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> jitter(0, 4'000'000);
  std::vector<std::uint8_t> mask;
  std::vector<std::pair<std::int64_t, int>> frame;  // log offset, camera
  for (int i = 0; i < n; i += 100) {
    frame.clear();
    for (int c = 0; c < 100 && i + c < n; ++c) frame.emplace_back(static_cast<std::int64_t>(i / 100) * 40'000'000 + jitter(rng), c);
    std::sort(frame.begin(), frame.end());
    for (const auto& [offset, c] : frame) {
      auto& s = sils[static_cast<std::size_t>(c)];
      mask.resize(300 + rng() % 2700);
      for (auto& b : mask) b = static_cast<std::uint8_t>(rng() % 64);
      s.mask(mask);
      s.frame_number(static_cast<std::uint64_t>(i / 100));
      const std::int64_t t = 1'700'000'000'000'000'000LL + offset;
      s.capture_time_ns(t - 2'000'000);
      const std::string cdr = pomnet::record::to_cdr(s);
      (void)w.write(ch[static_cast<std::size_t>(c / 4)], static_cast<std::uint32_t>(i + c), static_cast<std::uint64_t>(t),
                    static_cast<std::uint64_t>(s.capture_time_ns()), reinterpret_cast<const std::uint8_t*>(cdr.data()),
                    cdr.size());
    }
  }
  (void)w.close();
  (void)sink.close();
}

void bench_streaming_memory(int n, const std::string& dir) {
  const std::string path = dir + "/bench_record_stream.mcap";
  write_schedule_file(path, n, pomnet::mcap::Compression::kZstd);
  const double mb = std::filesystem::file_size(path) / 1e6;
  const auto baseline = run({POMNET_EXE, "info", "--help"}, dir + "/bench_info_help.log");
  const auto info = run({POMNET_EXE, "info", path}, dir + "/bench_info.log");
  const auto replay = run({POMNET_EXE, "replay", path, "--rate", "1000", "--wait", "0", "--quiet", "--domain", "213",
                           "--profile", std::string(POMNET_SOURCE_DIR) + "/deploy/profiles/loopback.xml"},
                          dir + "/bench_replay_stream.log");
  std::printf("streaming: %d silhouettes, file %.1f MB (zstd, 4 MiB chunks), %s\n"
              "  pomnet info --help (the executable alone): peak RSS %.1f MB\n"
              "  pomnet info:   exit %d, %.2f s, peak RSS %.1f MB\n"
              "  pomnet replay: exit %d, %.2f s (rate 1000), peak RSS %.1f MB\n    %s (rate 1000 compresses the schedule far below what DDS can publish: lateness here is not pacing)\n",
              n, mb, loadavg().c_str(), baseline.max_rss_kb / 1e3, info.code, info.seconds, info.max_rss_kb / 1e3, replay.code, replay.seconds,
              replay.max_rss_kb / 1e3, last_line_with(replay.output, "published").c_str());
  std::filesystem::remove(path);
}

void bench_real_replay(double seconds, const std::string& dir, bool realtime) {
  const std::string path = dir + "/bench_record_schedule.mcap";
  write_schedule_file(path, static_cast<int>(seconds * 2500), pomnet::mcap::Compression::kLz4);
  const std::string profile = std::string(POMNET_SOURCE_DIR) + "/deploy/profiles/loopback.xml";
  pomnet::dds::ParticipantOptions po;
  po.domain_id = 214;
  po.profile_file = profile;
  pomnet::dds::Participant participant(po);
  pomnet::dds::ReaderOptions ro;
  ro.partitions = pomnet::dds::partitions_for_rooms({"*"});
  pomnet::dds::Reader<pomnet::Silhouette> reader(participant, ro, [](const pomnet::Silhouette&) {});
  const std::string before = loadavg();
  std::vector<std::string> argv = {POMNET_EXE, "replay", path,      "--wait",   "5",
                                   "--quiet",  "--domain", "214", "--profile", profile};
  if (realtime) argv.push_back("--realtime");
  const auto r = run(argv, dir + "/bench_replay_schedule.log");
  std::printf("real pomnet replay%s: %.0f silhouettes over %.1f s (2500/s) via DDS, %s: exit %d, reader got %llu\n  %s\n",
              realtime ? " --realtime" : "", seconds * 2500, seconds, before.c_str(), r.code,
              static_cast<unsigned long long>(reader.received()),
              last_line_with(r.output, realtime && r.code != 0 ? "realtime" : "lateness").c_str());
  std::filesystem::remove(path);
}

void bench_replay_schedule(double seconds) {
  pomnet::dds::ParticipantOptions po;
  po.domain_id = 211;
  po.profile_file = std::string(POMNET_SOURCE_DIR) + "/deploy/profiles/loopback.xml";
  pomnet::dds::Participant participant(po);
  pomnet::dds::WriterOptions wo;
  wo.partitions = {pomnet::dds::partition_for_room("room0")};
  pomnet::dds::Writer<pomnet::Silhouette> writer(participant, wo);
  pomnet::dds::ReaderOptions ro;
  ro.partitions = pomnet::dds::partitions_for_rooms({"*"});
  pomnet::dds::Reader<pomnet::Silhouette> reader(participant, ro, [](const pomnet::Silhouette&) {});
  writer.wait_for_matched(1, std::chrono::seconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  auto sils = make_silhouettes(100);
  // The recorded schedule: 100 cameras at 25 fps, each camera's frame a
  // little jittered, as log times would be.
  std::vector<std::int64_t> schedule_ns;
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> jitter(0, 4'000'000);
  const int frames = static_cast<int>(seconds * 25);
  for (int f = 0; f < frames; ++f)
    for (int c = 0; c < 100; ++c) schedule_ns.push_back(f * 40'000'000LL + jitter(rng));
  std::sort(schedule_ns.begin(), schedule_ns.end());
  std::vector<std::string> cdr;
  for (const auto& s : sils) cdr.push_back(pomnet::record::to_cdr(s));
  std::vector<double> late_ms;
  late_ms.reserve(schedule_ns.size());
  const auto t0 = Clock::now();
  for (std::size_t i = 0; i < schedule_ns.size(); ++i) {
    const auto deadline = t0 + std::chrono::nanoseconds(schedule_ns[i]);
    pomnet::record::sleep_until_precise(deadline);
    late_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - deadline).count());
    pomnet::Silhouette s;
    pomnet::record::from_cdr(cdr[i % 100], s);  // as replay does: decode, then write
    writer.write(s);
  }
  std::sort(late_ms.begin(), late_ms.end());
  std::printf("replay schedule (in process, sleep_until_precise): %zu silhouettes over %.1f s (2500/s) via DDS, %s: "
              "publish error p50 %.3f ms, p99 %.3f ms, max %.3f ms; reader got %llu\n",
              late_ms.size(), seconds, loadavg().c_str(), late_ms[late_ms.size() / 2], late_ms[late_ms.size() * 99 / 100], late_ms.back(),
              static_cast<unsigned long long>(reader.received()));
}

// 3. The real `pomnet record` over DDS: 100 cameras x 25 fps of silhouettes
//    (2,500/s) plus 25 rooms' UWB at 40 Hz x 4 tags (4,000/s), paced, for
//    `seconds`; counts what reached the file and what the recorder dropped.
void bench_record_over_dds(double seconds, const std::string& dir) {
  const std::string out = dir + "/bench_record_dds.mcap";
  const std::string profile = std::string(POMNET_SOURCE_DIR) + "/deploy/profiles/loopback.xml";
  pomnet::ChildProcess rec({POMNET_EXE, "record", "--out", out, "--domain", "212", "--profile", profile, "--quiet",
                            "--topics", "pomnet/silhouettes,pomnet/uwb"},
                           dir + "/bench_record_dds.log");
  pomnet::dds::ParticipantOptions po;
  po.domain_id = 212;
  po.profile_file = profile;
  pomnet::dds::Participant participant(po);
  std::vector<std::unique_ptr<pomnet::dds::Writer<pomnet::Silhouette>>> sil;
  std::vector<std::unique_ptr<pomnet::dds::Writer<pomnet::UwbReading>>> uwb;
  for (int r = 0; r < 25; ++r) {
    pomnet::dds::WriterOptions wo;
    wo.partitions = {pomnet::dds::partition_for_room("room" + std::to_string(r))};
    sil.push_back(std::make_unique<pomnet::dds::Writer<pomnet::Silhouette>>(participant, wo));
    uwb.push_back(std::make_unique<pomnet::dds::Writer<pomnet::UwbReading>>(participant, wo));
  }
  for (auto& w : sil) w->wait_for_matched(1, std::chrono::seconds(20));
  for (auto& w : uwb) w->wait_for_matched(1, std::chrono::seconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  auto sils = make_silhouettes(100);
  std::uint64_t sent = 0, bytes = 0;
  const int ticks = static_cast<int>(seconds * 25);
  const auto t0 = Clock::now();
  for (int f = 0; f < ticks; ++f) {
    pomnet::record::sleep_until_precise(t0 + std::chrono::milliseconds(40) * f);
    for (int c = 0; c < 100; ++c) {
      auto& s = sils[static_cast<std::size_t>(c)];
      s.frame_number(static_cast<std::uint64_t>(f));
      s.capture_time_ns(static_cast<std::int64_t>(f) * 40'000'000);
      sil[static_cast<std::size_t>(c / 4)]->write(s);
      bytes += s.mask().size();
      ++sent;
    }
    for (int r = 0; r < 25; ++r)
      for (int t = 0; t < 4; ++t)
        for (int k = 0; k < 2; ++k) {  // 2 readings per 40 ms tick per tag: 50 Hz
          pomnet::UwbReading u;
          u.room("room" + std::to_string(r));
          u.tag(std::to_string(t));
          u.capture_time_ns(static_cast<std::int64_t>(f) * 40'000'000 + k);
          uwb[static_cast<std::size_t>(r)]->write(u);
          ++sent;
        }
  }
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  rec.stop(std::chrono::seconds(20));
  auto file = pomnet::mcap::read_file(out, pomnet::mcap::ReadOptions{false, true});
  const std::string log = rec.log();
  const auto line = log.rfind("pomnet record:");
  std::printf("record over DDS: sent %llu samples (%.0f/s, %.1f MB/s of masks) in %.1f s; file holds %llu (%.2f%%)\n  %s",
              static_cast<unsigned long long>(sent), sent / wall, bytes / wall / 1e6, wall,
              static_cast<unsigned long long>(file ? file->statistics.message_count : 0),
              file ? 100.0 * file->statistics.message_count / sent : 0.0,
              line == std::string::npos ? log.c_str() : log.substr(line).c_str());
  std::filesystem::remove(out);
}

}  // namespace

int main(int argc, char** argv) {
  int n = 200'000;
  double seconds = 4;
  bool replay_only = false;
  std::string dir = std::filesystem::temp_directory_path().string();
  namespace options = pomnet::options;
  CLI::App app{"Times the MCAP writer, replay scheduling, real replays and recording over DDS.", "bench_record"};
  options::setup(app, "[options]");
  app.add_option("--messages", n, "silhouettes of the writer and streaming sections")
      ->option_text("N")
      ->check(options::whole(1, 100000000));
  options::add_seconds(app, "--seconds", seconds, "length of the replay and record-over-DDS runs", 0.1, 1e6);
  app.add_option("--dir", dir, "where the files go (default the temporary directory)")->option_text("DIR");
  app.add_flag("--replay-only", replay_only, "only sections 2 and 5 (replay timing)");
  if (const auto code = options::parse(app, argc, argv)) return *code;
  if (!replay_only) bench_writer(n, dir);
  bench_replay_schedule(seconds);
  bench_real_replay(seconds, dir, false);
  bench_real_replay(seconds, dir, true);
  if (replay_only) return 0;
  bench_streaming_memory(n, dir);
  bench_record_over_dds(seconds, dir);
  return 0;
}
