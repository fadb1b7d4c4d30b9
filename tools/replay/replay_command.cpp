// pomnet replay FILE...: republishes recorded samples with their original
// timing (log time relative to the window's start, scaled by --rate) and the
// QoS that pomnet's readers expect (common/dds qos.hpp, per topic).
//
// Files are streamed: a decoder thread reads each file chunk by chunk
// (pomnet::mcap::Reader), merges the files by log time, decodes each CDR
// sample into its IDL type ahead of time and hands it over through a bounded
// queue; the player thread only waits for the deadline and writes, so that
// neither decoding nor allocation sits on the timing path.
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/partition.hpp"
#include "pomnet/dds/qos.hpp"
#include "pomnet/dds/shutdown.hpp"
#include "pomnet/mcap/mcap.hpp"
#include "pomnet/dds/participant_options.hpp"
#include "pomnet/options/options.hpp"
#include "pomnet/record/playback.hpp"
#include "pomnet/record/record_common.hpp"
#include "pomnet/tools/commands.hpp"

namespace pomnet::tools {
namespace {

using SteadyClock = std::chrono::steady_clock;

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(SteadyClock::now().time_since_epoch()).count();
}

struct Options {
  std::vector<std::string> files;
  double rate = 1.0;
  std::optional<record::TimeSpec> start, end;
  std::vector<std::string> topics;
  bool loop = false;
  bool paused = false;
  bool no_keyboard = false;
  bool realtime = false;
  std::string room;
  std::string partition;
  double wait_s = 1.0;
  bool quiet = false;
  dds::ParticipantOptions dds;
};

constexpr const char* kReplayDescription =
    "Republishes recorded pomnet samples over DDS with their original timing and\n"
    "the QoS of their topic, each in its room's partition (pomnet.room.<room>).\n"
    "Files are read chunk by chunk (memory stays bounded) and merged by log time.\n"
    "Keys, when stdin is a terminal: space pause/resume, s step one message\n"
    "(pauses first when playing), q quit. A progress bar (position, percent,\n"
    "rate) is drawn on stderr when it is a terminal.";

// The option table over `o`; --help is generated from it.
void add_options(CLI::App& app, Options& o) {
  options::setup(app, "FILE.mcap... [options]");
  app.add_option("files", o.files, "MCAP recordings, merged by log time")->option_text("FILE.mcap...");
  app.add_option("--rate", o.rate, "speed factor (2 = twice as fast)")->option_text("R")->check(options::positive());
  const auto time_opt = [](std::optional<record::TimeSpec>& target) {
    return [&target](const std::string& v) {
      auto t = record::parse_time_spec(v);
      if (!t) return t.status();
      target = *t;
      return Status::ok_status();
    };
  };
  options::add_parsed(app, "--start", "T",
                      "begin at T: an offset from the first message (12.5, 12.5s,\n250ms, 2m, 1h) or a UTC time "
                      "(2026-12-13T10:00:00Z,\n2026-12-13T11:00:00.5+01:00) (default: the first message)",
                      time_opt(o.start));
  options::add_parsed(app, "--end", "T", "stop at T (same forms as --start) (default: the last message)",
                      time_opt(o.end));
  options::add_list(app, "--topics", "a,b", o.topics, "only these topics (default all in the file)");
  app.add_flag("--loop", o.loop, "start again at the end, until SIGINT/SIGTERM or q");
  app.add_flag("--paused", o.paused, "start paused (space plays, s steps)");
  app.add_flag("--no-keyboard", o.no_keyboard, "do not read keys even when stdin is a terminal");
  app.add_flag("--realtime", o.realtime,
               "pace from a SCHED_FIFO thread (root or CAP_SYS_NICE): samples\nleave on time even on a busy "
               "machine; an error when not permitted");
  app.add_option("--partition-room", o.room,
                 "publish every room-scoped sample in ROOM's partition,\nwith its room field set to ROOM")
      ->option_text("ROOM");
  app.add_option("--partition", o.partition,
                 "publish every room-scoped sample in DDS partition NAME\n(room fields unchanged)")
      ->option_text("NAME");
  options::add_seconds(app, "--wait", o.wait_s, "wait up to S seconds for a subscriber before playing", 0, 1e9);
  app.add_flag("--quiet", o.quiet, "no progress bar");
  dds::add_participant_options(app, o.dds);
}

// ------------------------------------------------------------ publishers

// A decoded sample, ready to write.
class Prepared {
 public:
  virtual ~Prepared() = default;
  virtual bool publish() = 0;
};

class ChannelPublisher {
 public:
  virtual ~ChannelPublisher() = default;
  // Decodes (decoder thread); null when the bytes do not decode.
  virtual std::unique_ptr<Prepared> prepare(const std::string& cdr) = 0;
  virtual int matched() const = 0;
  virtual std::uint64_t decode_errors() const = 0;
};

template <typename T>
class TypedPublisher final : public ChannelPublisher {
 public:
  TypedPublisher(dds::Participant& p, const std::string& partition, std::string room_override)
      : writer_(p, options(partition)), room_(std::move(room_override)) {}
  std::unique_ptr<Prepared> prepare(const std::string& cdr) override {
    auto s = std::make_unique<Sample>(writer_);
    if (!record::from_cdr(cdr, s->sample)) {
      ++decode_errors_;
      return nullptr;
    }
    if constexpr (!std::is_same_v<T, pomnet::NodeStatus>) {
      if (!room_.empty()) s->sample.room(room_);
    }
    return s;
  }
  int matched() const override { return writer_.matched(); }
  std::uint64_t decode_errors() const override { return decode_errors_.load(); }

 private:
  struct Sample final : Prepared {
    explicit Sample(dds::Writer<T>& w) : writer(w) {}
    bool publish() override { return writer.write(sample); }
    dds::Writer<T>& writer;
    T sample;
  };
  static dds::WriterOptions options(const std::string& partition) {
    dds::WriterOptions o;
    if (!partition.empty()) o.partitions = {partition};
    // The QoS pomnet's readers expect for this topic (reliability,
    // durability, ownership, liveliness), from common/dds: never its own.
    o.qos = dds::default_writer_qos<T>();
    return o;
  }
  dds::Writer<T> writer_;
  std::string room_;
  std::atomic<std::uint64_t> decode_errors_{0};
};

std::unique_ptr<ChannelPublisher> make_publisher(dds::Participant& p, const std::string& type, const std::string& room,
                                                 const Options& o) {
  const std::string part = !o.partition.empty() ? o.partition : dds::partition_for_room(o.room.empty() ? room : o.room);
  if (type == dds::kSilhouetteType) return std::make_unique<TypedPublisher<pomnet::Silhouette>>(p, part, o.room);
  if (type == dds::kUwbReadingType) return std::make_unique<TypedPublisher<pomnet::UwbReading>>(p, part, o.room);
  if (type == dds::kOccupancyMapType) return std::make_unique<TypedPublisher<pomnet::OccupancyMap>>(p, part, o.room);
  if (type == dds::kDetectionsType) return std::make_unique<TypedPublisher<pomnet::Detections>>(p, part, o.room);
  if (type == dds::kTracksType) return std::make_unique<TypedPublisher<pomnet::Tracks>>(p, part, o.room);
  if (type == dds::kNodeStatusType) return std::make_unique<TypedPublisher<pomnet::NodeStatus>>(p, "", "");
  return nullptr;
}

// ------------------------------------------------------------ decode ahead

struct Entry {
  enum Kind { kSample, kRoundStart, kEnd } kind = kSample;
  std::uint64_t log_time = 0;
  std::unique_ptr<Prepared> sample;
  std::size_t bytes = 0;
};

// Bounded by count and bytes; the decoder blocks when it is full.
class EntryQueue {
 public:
  void push(Entry e, const std::atomic<bool>& cancel) {
    std::unique_lock lock(mutex_);
    not_full_.wait(lock, [&] { return cancel.load() || (items_.size() < kMaxItems && bytes_ < kMaxBytes); });
    if (cancel.load()) return;
    bytes_ += e.bytes;
    items_.push_back(std::move(e));
    not_empty_.notify_one();
  }
  Entry pop() {
    std::unique_lock lock(mutex_);
    not_empty_.wait(lock, [&] { return !items_.empty(); });
    Entry e = std::move(items_.front());
    items_.pop_front();
    bytes_ -= e.bytes;
    not_full_.notify_one();
    return e;
  }
  void wake_all() {
    std::lock_guard lock(mutex_);
    not_full_.notify_all();
  }

 private:
  static constexpr std::size_t kMaxItems = 4096;
  static constexpr std::size_t kMaxBytes = 64u << 20;
  std::mutex mutex_;
  std::condition_variable not_full_, not_empty_;
  std::deque<Entry> items_;
  std::size_t bytes_ = 0;
};

struct Cursor {
  mcap::Reader reader;
  std::map<std::uint16_t, ChannelPublisher*> by_channel;
  mcap::Message head;
  bool has = false;
};

class Decoder {
 public:
  Decoder(std::vector<Cursor>& cursors, std::uint64_t begin, std::uint64_t end, bool loop, EntryQueue& queue)
      : cursors_(cursors), begin_(begin), end_(end), loop_(loop), queue_(queue) {}
  ~Decoder() { stop(); }
  void start() { thread_ = std::thread([this] { run(); }); }
  void stop() {
    cancel_ = true;
    queue_.wake_all();
    if (thread_.joinable()) thread_.join();
  }
  std::uint64_t skipped() const { return skipped_; }
  const std::string& error() const { return error_; }  // read after the kEnd entry

 private:
  bool advance(Cursor& c) {
    while (true) {
      auto more = c.reader.next(c.head);
      if (!more) {
        error_ = more.error();
        return c.has = false;
      }
      if (!*more || c.head.log_time > end_) return c.has = false;
      if (c.head.log_time < begin_) continue;
      if (!c.by_channel.count(c.head.channel_id)) {
        ++skipped_;
        continue;
      }
      return c.has = true;
    }
  }
  void run() {
    do {
      for (auto& c : cursors_) {
        c.reader.seek(begin_);
        advance(c);
      }
      queue_.push(Entry{Entry::kRoundStart, 0, nullptr, 0}, cancel_);
      while (!cancel_ && error_.empty()) {
        Cursor* next = nullptr;
        for (auto& c : cursors_)
          if (c.has && (!next || c.head.log_time < next->head.log_time)) next = &c;
        if (!next) break;
        auto sample = next->by_channel[next->head.channel_id]->prepare(next->head.data);
        if (sample)  // else counted by the publisher
          queue_.push(Entry{Entry::kSample, next->head.log_time, std::move(sample), next->head.data.size()}, cancel_);
        advance(*next);
      }
    } while (loop_ && !cancel_ && error_.empty());
    queue_.push(Entry{Entry::kEnd, 0, nullptr, 0}, cancel_);
  }

  std::vector<Cursor>& cursors_;
  std::uint64_t begin_, end_;
  bool loop_;
  EntryQueue& queue_;
  std::thread thread_;
  std::atomic<bool> cancel_{false};
  std::uint64_t skipped_ = 0;
  std::string error_;
};

// ------------------------------------------------------------ terminal

// Raw (non-canonical, no echo) stdin while replaying, restored on exit, on
// SIGINT/SIGTERM (the normal way out) and on fatal signals.
termios g_saved_termios{};
volatile std::sig_atomic_t g_termios_saved = 0;

void restore_terminal() {
  if (g_termios_saved) tcsetattr(STDIN_FILENO, TCSANOW, &g_saved_termios);
}

extern "C" void restore_and_reraise(int sig) {
  restore_terminal();
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

class Keyboard {
 public:
  explicit Keyboard(bool wanted) {
    if (!wanted || !isatty(STDIN_FILENO) || tcgetattr(STDIN_FILENO, &g_saved_termios) != 0) return;
    g_termios_saved = 1;
    termios raw = g_saved_termios;
    raw.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO));  // ISIG stays: Ctrl-C is still SIGINT
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    if (tcsetattr(STDIN_FILENO, TCSANOW, &raw) != 0) {
      g_termios_saved = 0;
      return;
    }
    std::atexit(restore_terminal);
    for (int sig : {SIGHUP, SIGQUIT, SIGABRT, SIGSEGV, SIGBUS, SIGFPE}) std::signal(sig, restore_and_reraise);
    enabled_ = true;
  }
  ~Keyboard() { restore_terminal(); }
  Keyboard(const Keyboard&) = delete;
  Keyboard& operator=(const Keyboard&) = delete;
  bool enabled() const { return enabled_; }
  // A key, waiting up to timeout_ms; 0 when none.
  char key(int timeout_ms) {
    if (!enabled_) {
      if (timeout_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
      return 0;
    }
    pollfd p{STDIN_FILENO, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return 0;
    char c = 0;
    return ::read(STDIN_FILENO, &c, 1) == 1 ? c : 0;
  }

 private:
  bool enabled_ = false;
};

}  // namespace

int run_replay(int argc, char** argv) {
  Options opts;
  {
    CLI::App app{kReplayDescription, "pomnet replay"};
    add_options(app, opts);
    if (const auto code = options::parse(app, argc, argv)) return *code;
    const char* error = opts.files.empty() ? "no file given"
                        : !opts.room.empty() && !opts.partition.empty()
                            ? "--partition-room and --partition exclude each other"
                            : nullptr;
    if (error != nullptr) {
      std::fprintf(stderr, "pomnet replay: %s (see pomnet replay --help)\n", error);
      return kExitUsage;
    }
  }
  std::vector<Cursor> cursors(opts.files.size());
  std::uint64_t first = UINT64_MAX, last = 0;
  for (std::size_t i = 0; i < opts.files.size(); ++i) {
    if (auto s = cursors[i].reader.open(opts.files[i]); !s.ok()) {
      std::fprintf(stderr, "pomnet replay: %s\n", s.message.c_str());
      return 1;
    }
    const auto& f = cursors[i].reader.file();
    if (f.recovered) std::fprintf(stderr, "pomnet replay: %s: %s\n", opts.files[i].c_str(), f.recovery_note.c_str());
    if (f.statistics.message_count > 0) {
      first = std::min(first, f.statistics.message_start_time);
      last = std::max(last, f.statistics.message_end_time);
    }
  }
  if (first == UINT64_MAX) {
    std::fprintf(stderr, "pomnet replay: nothing to replay\n");
    return 0;
  }
  const std::uint64_t begin_t = opts.start ? opts.start->resolve(first) : first;
  const std::uint64_t end_t = opts.end ? opts.end->resolve(first) : last;
  if (end_t < begin_t) {
    std::fprintf(stderr, "pomnet replay: --end is before --start\n");
    return 2;
  }
  auto& stop = dds::ShutdownSignal::install();
  try {
    if (opts.dds.name.empty()) opts.dds.name = "pomnet-replay";
    dds::Participant participant(opts.dds);
    std::map<std::string, std::unique_ptr<ChannelPublisher>> publishers;  // type|room
    for (auto& c : cursors) {
      const auto& f = c.reader.file();
      for (const auto& [id, ch] : f.channels) {
        if (!opts.topics.empty() &&
            std::find(opts.topics.begin(), opts.topics.end(), ch.topic) == opts.topics.end())
          continue;
        const auto s = f.schemas.find(ch.schema_id);
        if (s == f.schemas.end() || ch.message_encoding != "cdr") continue;  // e.g. the Foxglove views
        const auto room_it = ch.metadata.find("room");
        const std::string room = room_it == ch.metadata.end() ? "" : room_it->second;
        const std::string key = s->second.name + "|" + room;
        auto it = publishers.find(key);
        if (it == publishers.end()) {
          auto pub = make_publisher(participant, s->second.name, room, opts);
          if (!pub) {
            std::fprintf(stderr, "pomnet replay: channel %s: unknown type %s, skipped\n", ch.topic.c_str(),
                         s->second.name.c_str());
            continue;
          }
          it = publishers.emplace(key, std::move(pub)).first;
        }
        c.by_channel[id] = it->second.get();
      }
    }
    EntryQueue queue;
    Decoder decoder(cursors, begin_t, end_t, opts.loop, queue);
    decoder.start();  // decodes ahead while the writers match
    // Let subscribers match before the first sample.
    const auto wait_until = SteadyClock::now() + std::chrono::duration<double>(opts.wait_s);
    while (SteadyClock::now() < wait_until && !stop.stop_requested()) {
      bool any = false;
      for (const auto& [k, p] : publishers) any |= p->matched() > 0;
      if (any) {
        std::this_thread::sleep_for(std::chrono::milliseconds(200));  // volatile samples right after a match can be lost
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    const double total_s = static_cast<double>(end_t - begin_t) * 1e-9;
    std::fprintf(stderr, "pomnet replay: %.3f s of %zu file(s) at rate %.3g, %zu writers (domain %d)%s\n", total_s,
                 opts.files.size(), opts.rate, publishers.size(), participant.domain_id(),
                 opts.paused ? ", paused" : "");
    // On a busy machine a normal thread may wait milliseconds for a core after
    // its sleep ends; a real-time one preempts at once, so it can also sleep
    // closer to each deadline before spinning.
    auto spin = std::chrono::microseconds(1000);
    if (opts.realtime) {
      sched_param sp{};
      sp.sched_priority = 10;
      if (const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp); err != 0) {
        std::fprintf(stderr, "pomnet replay: --realtime: cannot switch to SCHED_FIFO priority 10: %s\n",
                     std::strerror(err));
        return 2;
      }
      spin = std::chrono::microseconds(100);
    }
    Keyboard keyboard(!opts.no_keyboard);
    const bool bar = !opts.quiet && isatty(STDERR_FILENO);
    record::PlaybackClock clock(opts.rate, opts.paused, steady_ns());
    record::LatencyHistogram lateness;
    std::uint64_t published = 0, failures = 0;
    std::int64_t last_bar = 0;
    bool quit = false;
    const auto draw = [&](std::int64_t now) {
      if (!bar || now - last_bar < 100'000'000) return;
      last_bar = now;
      const std::string line =
          record::progress_line(static_cast<double>(clock.position(now)) * 1e-9, total_s, opts.rate, published,
                                clock.paused());
      std::fprintf(stderr, "\r%s\x1b[K", line.c_str());
    };
    const auto handle_key = [&](char k) {
      const std::int64_t now = steady_ns();
      if (k == ' ') clock.toggle(now);
      else if (k == 's' || k == 'S') clock.step(now);
      else if (k == 'q' || k == 'Q') quit = true;
      if (k) last_bar = 0;
    };
    while (!quit && !stop.stop_requested()) {
      Entry e = queue.pop();
      if (e.kind == Entry::kEnd) break;
      if (e.kind == Entry::kRoundStart) {
        clock.restart(steady_ns());
        continue;
      }
      const auto offset = static_cast<std::int64_t>(e.log_time - begin_t);
      while (!quit && !stop.stop_requested()) {
        const std::int64_t now = steady_ns();
        draw(now);
        const auto deadline = clock.deadline(offset, now);
        if (!deadline) {  // paused: wait for a key
          handle_key(keyboard.key(50));
          continue;
        }
        const std::int64_t left = *deadline - now;
        if (left > 60'000'000) {  // far: wait in slices, keys and stop stay responsive
          handle_key(keyboard.key(static_cast<int>(std::min<std::int64_t>(50, (left - 10'000'000) / 1'000'000))));
          continue;
        }
        if (keyboard.enabled()) {
          if (const char k = keyboard.key(0)) {
            handle_key(k);
            continue;
          }
        }
        const bool step = clock.step_pending();
        const auto due = SteadyClock::time_point(std::chrono::nanoseconds(*deadline));
        record::sleep_until_precise(due, spin);
        const std::int64_t at = steady_ns();
        if (!step) lateness.add(static_cast<double>(at - *deadline) * 1e-6);
        if (e.sample->publish()) ++published;
        else ++failures;
        clock.played(offset, at);
        break;
      }
    }
    decoder.stop();
    if (bar) {
      last_bar = 0;
      draw(steady_ns());
      std::fprintf(stderr, "\n");
    }
    if (!decoder.error().empty()) {
      std::fprintf(stderr, "pomnet replay: %s\n", decoder.error().c_str());
      return 1;
    }
    // Let reliable samples reach their readers.
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    std::uint64_t decode_errors = 0;
    for (const auto& [k, p] : publishers) decode_errors += p->decode_errors();
    std::fprintf(stderr,
                 "pomnet replay: published %llu, failed %llu, skipped %llu; publish lateness vs schedule "
                 "p50 %.3f ms, p99 %.3f ms, max %.3f ms\n",
                 static_cast<unsigned long long>(published), static_cast<unsigned long long>(failures + decode_errors),
                 static_cast<unsigned long long>(decoder.skipped()), lateness.percentile(0.5),
                 lateness.percentile(0.99), lateness.max());
    return failures + decode_errors == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pomnet replay: %s\n", e.what());
    return 1;
  }
}

}  // namespace pomnet::tools
