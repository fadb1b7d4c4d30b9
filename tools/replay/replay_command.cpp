// pomnet replay FILE...: republishes recorded samples with their original
// timing (log time relative to the first, scaled by --rate, absolute-deadline
// sleeps so that error does not accumulate) and each topic's QoS class.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/partition.hpp"
#include "pomnet/dds/shutdown.hpp"
#include "pomnet/mcap/mcap.hpp"
#include "pomnet/record/record_common.hpp"
#include "pomnet/tools/commands.hpp"

namespace pomnet::tools {
namespace {

constexpr const char* kHelp =
    "usage: pomnet replay FILE.mcap... [options]\n"
    "Republishes recorded pomnet samples over DDS with their original timing and\n"
    "QoS class, each in its room's partition (pomnet.room.<room>).\n"
    "  --rate R               speed factor (default 1; 2 = twice as fast)\n"
    "  --start S              skip the first S seconds (offset from the first message)\n"
    "  --end S                stop at S seconds (offset from the first message)\n"
    "  --topics a,b           only these topics (default all in the file)\n"
    "  --loop                 start again at the end, until SIGINT/SIGTERM\n"
    "  --partition-room ROOM  publish every room-scoped sample in ROOM's partition,\n"
    "                         with its room field set to ROOM\n"
    "  --wait S               wait up to S seconds for a subscriber before playing (default 1)\n"
    "  --quiet                no progress line\n";

struct Options {
  std::vector<std::string> files;
  double rate = 1.0;
  double start_s = 0, end_s = -1;
  std::vector<std::string> topics;
  bool loop = false;
  std::string room;
  double wait_s = 1.0;
  bool quiet = false;
  dds::ParticipantOptions dds;
};

double number(const std::string& opt, const char* v, bool allow_zero) {
  char* end = nullptr;
  const double x = std::strtod(v, &end);
  if (end == v || *end != '\0' || !std::isfinite(x) || x < 0 || (!allow_zero && x == 0))
    throw std::invalid_argument(opt + ": expected a " + (allow_zero ? "non-negative" : "positive") +
                                " number, got \"" + v + "\"");
  return x;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    if (const int n = dds::parse_participant_option(argc, argv, i, o.dds); n > 0) {
      i += n - 1;
    } else if (a == "--rate") {
      o.rate = number(a, value(), false);
    } else if (a == "--start") {
      o.start_s = number(a, value(), true);
    } else if (a == "--end") {
      o.end_s = number(a, value(), true);
    } else if (a == "--topics") {
      o.topics = record::split_list(value());
    } else if (a == "--loop") {
      o.loop = true;
    } else if (a == "--partition-room") {
      o.room = value();
    } else if (a == "--wait") {
      o.wait_s = number(a, value(), true);
    } else if (a == "--quiet") {
      o.quiet = true;
    } else if (!a.empty() && a[0] == '-') {
      throw std::invalid_argument("unknown option \"" + a + "\" (see pomnet replay --help)");
    } else {
      o.files.push_back(a);
    }
  }
  if (o.files.empty()) throw std::invalid_argument("no file given (see pomnet replay --help)");
  if (o.end_s >= 0 && o.end_s < o.start_s) throw std::invalid_argument("--end is before --start");
  return o;
}

// Publishes one channel's CDR messages as T.
class ChannelPublisher {
 public:
  virtual ~ChannelPublisher() = default;
  virtual bool publish(const std::string& cdr) = 0;
  virtual int matched() const = 0;
  virtual std::uint64_t failed() const = 0;
};

template <typename T>
class TypedPublisher final : public ChannelPublisher {
 public:
  TypedPublisher(dds::Participant& p, const std::string& partition, std::string room_override)
      : writer_(p, options(partition)), room_(std::move(room_override)) {}
  bool publish(const std::string& cdr) override {
    T sample;
    if (!record::from_cdr(cdr, sample)) {
      ++decode_errors_;
      return false;
    }
    if constexpr (!std::is_same_v<T, pomnet::NodeStatus>) {
      if (!room_.empty()) sample.room(room_);
    }
    return writer_.write(sample);
  }
  int matched() const override { return writer_.matched(); }
  std::uint64_t failed() const override { return writer_.failed() + decode_errors_; }

 private:
  static dds::WriterOptions options(const std::string& partition) {
    dds::WriterOptions o;
    if (!partition.empty()) o.partitions = {partition};
    return o;
  }
  dds::Writer<T> writer_;
  std::string room_;
  std::uint64_t decode_errors_ = 0;
};

std::unique_ptr<ChannelPublisher> make_publisher(dds::Participant& p, const std::string& type,
                                                 const std::string& room, const std::string& override_room) {
  const std::string r = override_room.empty() ? room : override_room;
  const std::string part = dds::partition_for_room(r);
  if (type == dds::kSilhouetteType) return std::make_unique<TypedPublisher<pomnet::Silhouette>>(p, part, override_room);
  if (type == dds::kUwbReadingType) return std::make_unique<TypedPublisher<pomnet::UwbReading>>(p, part, override_room);
  if (type == dds::kOccupancyMapType)
    return std::make_unique<TypedPublisher<pomnet::OccupancyMap>>(p, part, override_room);
  if (type == dds::kDetectionsType) return std::make_unique<TypedPublisher<pomnet::Detections>>(p, part, override_room);
  if (type == dds::kNodeStatusType) return std::make_unique<TypedPublisher<pomnet::NodeStatus>>(p, "", "");
  return nullptr;
}

struct Entry {
  std::uint64_t log_time;
  ChannelPublisher* publisher;
  const std::string* cdr;
};

}  // namespace

int run_replay(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::string_view(argv[i]) == "--help" || std::string_view(argv[i]) == "-h") {
      std::printf("%s%s", kHelp, dds::kParticipantOptionsHelp);
      return 0;
    }
  Options options;
  try {
    options = parse(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pomnet replay: %s\n", e.what());
    return 2;
  }
  std::vector<mcap::File> files;
  for (const auto& path : options.files) {
    auto f = mcap::read_file(path);
    if (!f) {
      std::fprintf(stderr, "pomnet replay: %s\n", f.error().c_str());
      return 1;
    }
    if (f->recovered) std::fprintf(stderr, "pomnet replay: %s: %s\n", path.c_str(), f->recovery_note.c_str());
    files.push_back(std::move(*f));
  }
  auto& stop = dds::ShutdownSignal::install();
  try {
    if (options.dds.name.empty()) options.dds.name = "pomnet-replay";
    dds::Participant participant(options.dds);
    std::map<std::string, std::unique_ptr<ChannelPublisher>> publishers;  // type|room
    std::vector<Entry> entries;
    std::uint64_t skipped_unknown = 0;
    for (const auto& f : files) {
      std::map<std::uint16_t, ChannelPublisher*> by_channel;
      for (const auto& [id, ch] : f.channels) {
        if (!options.topics.empty() &&
            std::find(options.topics.begin(), options.topics.end(), ch.topic) == options.topics.end())
          continue;
        const auto s = f.schemas.find(ch.schema_id);
        if (s == f.schemas.end() || ch.message_encoding != "cdr") continue;
        const auto room_it = ch.metadata.find("room");
        const std::string room = room_it == ch.metadata.end() ? "" : room_it->second;
        const std::string key = s->second.name + "|" + room;
        auto it = publishers.find(key);
        if (it == publishers.end()) {
          auto pub = make_publisher(participant, s->second.name, room, options.room);
          if (!pub) {
            std::fprintf(stderr, "pomnet replay: channel %s: unknown type %s, skipped\n", ch.topic.c_str(),
                         s->second.name.c_str());
            continue;
          }
          it = publishers.emplace(key, std::move(pub)).first;
        }
        by_channel[id] = it->second.get();
      }
      for (const auto& m : f.messages) {
        auto it = by_channel.find(m.channel_id);
        if (it == by_channel.end()) {
          ++skipped_unknown;
          continue;
        }
        entries.push_back({m.log_time, it->second, &m.data});
      }
    }
    std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) { return a.log_time < b.log_time; });
    if (entries.empty()) {
      std::fprintf(stderr, "pomnet replay: nothing to replay\n");
      return 0;
    }
    const std::uint64_t first = entries.front().log_time;
    const std::uint64_t begin_t = first + static_cast<std::uint64_t>(options.start_s * 1e9);
    const std::uint64_t end_t = options.end_s >= 0 ? first + static_cast<std::uint64_t>(options.end_s * 1e9)
                                                   : entries.back().log_time;
    std::vector<Entry> play;
    for (const auto& e : entries)
      if (e.log_time >= begin_t && e.log_time <= end_t) play.push_back(e);
    // Let subscribers match before the first sample.
    const auto wait_until = std::chrono::steady_clock::now() + std::chrono::duration<double>(options.wait_s);
    while (std::chrono::steady_clock::now() < wait_until && !stop.stop_requested()) {
      bool any = false;
      for (const auto& [k, p] : publishers) any |= p->matched() > 0;
      if (any) {
        std::this_thread::sleep_for(std::chrono::milliseconds(200));  // volatile samples right after a match can be lost
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    std::fprintf(stderr, "pomnet replay: %zu messages, %.3f s at rate %.3g, %zu writers (domain %d)\n", play.size(),
                 (end_t - begin_t) * 1e-9, options.rate, publishers.size(), participant.domain_id());
    std::vector<double> lateness_ms;
    lateness_ms.reserve(play.size());
    std::uint64_t published = 0, failures = 0;
    do {
      const auto t0 = std::chrono::steady_clock::now();
      auto last_print = t0;
      for (const auto& e : play) {
        if (stop.stop_requested()) break;
        const auto offset = std::chrono::nanoseconds(
            static_cast<std::int64_t>(static_cast<double>(e.log_time - play.front().log_time) / options.rate));
        const auto deadline = t0 + offset;
        record::sleep_until_precise(deadline);
        const auto now = std::chrono::steady_clock::now();
        lateness_ms.push_back(std::chrono::duration<double, std::milli>(now - deadline).count());
        if (e.publisher->publish(*e.cdr)) ++published;
        else ++failures;
        if (!options.quiet && now - last_print >= std::chrono::milliseconds(500)) {
          last_print = now;
          const double played = (e.log_time - play.front().log_time) * 1e-9;
          const double wall = std::chrono::duration<double>(now - t0).count();
          std::fprintf(stderr, "\r%8.2f / %.2f s  rate %.2fx  %llu published ", played,
                       (play.back().log_time - play.front().log_time) * 1e-9, wall > 0 ? played / wall : 0.0,
                       static_cast<unsigned long long>(published));
        }
      }
    } while (options.loop && !stop.stop_requested());
    // Let reliable samples reach their readers.
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    std::sort(lateness_ms.begin(), lateness_ms.end());
    auto pct = [&](double q) {
      return lateness_ms.empty() ? 0.0 : lateness_ms[static_cast<std::size_t>(q * (lateness_ms.size() - 1))];
    };
    if (!options.quiet) std::fprintf(stderr, "\n");
    std::fprintf(stderr,
                 "pomnet replay: published %llu, failed %llu, skipped %llu; publish lateness vs schedule "
                 "p50 %.3f ms, p99 %.3f ms, max %.3f ms\n",
                 static_cast<unsigned long long>(published), static_cast<unsigned long long>(failures),
                 static_cast<unsigned long long>(skipped_unknown), pct(0.5), pct(0.99),
                 lateness_ms.empty() ? 0.0 : lateness_ms.back());
    return failures == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pomnet replay: %s\n", e.what());
    return 1;
  }
}

}  // namespace pomnet::tools
