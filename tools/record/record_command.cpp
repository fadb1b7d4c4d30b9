// pomnet record: subscribes to pomnet topics and writes MCAP (see --help).
//
// DDS listener threads serialize each sample back to its CDR bytes and push
// it onto a bounded queue; one writer thread drains the queue into the MCAP
// writer. A full queue drops the sample and counts it (never silently).
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <ctime>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "pomnet/clock.hpp"
#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/partition.hpp"
#include "pomnet/dds/shutdown.hpp"
#include "pomnet/dds/status_reporter.hpp"
#include "pomnet/mcap/mcap.hpp"
#include "pomnet/record/foxglove.hpp"
#include "pomnet/dds/participant_options.hpp"
#include "pomnet/options/options.hpp"
#include "pomnet/record/record_common.hpp"
#include "pomnet/tools/commands.hpp"

namespace pomnet::tools {
namespace {

struct Options {
  std::string out;
  std::vector<std::string> topics;
  std::vector<std::string> rooms{"*"};
  mcap::Compression compression = mcap::Compression::kZstd;
  std::size_t chunk_size = 4u << 20;
  std::int64_t chunk_duration_ns = 1'000'000'000;
  std::uint64_t split_bytes = 0;
  std::int64_t split_ns = 0;
  double duration_s = 0;
  std::size_t queue_bytes = 256u << 20;
  bool quiet = false;
  bool foxglove = false;
  dds::ParticipantOptions dds;
};

std::string default_out() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "pomnet_%Y%m%d_%H%M%S.mcap", &tm);
  return buf;
}

constexpr const char* kRecordDescription =
    "Records pomnet DDS topics into MCAP files (schemas: the IDL text, omgidl;\n"
    "messages: the CDR bytes as sent; log time = receive time, publish time =\n"
    "the sample's capture/set time). SIGINT/SIGTERM ends the file cleanly.";

// The option table over `o`; --help is generated from it.
void add_options(CLI::App& app, Options& o) {
  options::setup(app, "[options]");
  app.add_option("--out", o.out,
                 "output (default pomnet_YYYYmmdd_HHMMSS.mcap); with a split,\nFILE_000.mcap, FILE_001.mcap, ...")
      ->option_text("FILE.mcap");
  options::add_parsed(app, "--topics", "a,b",
                      "topics to record (default all: pomnet/silhouettes,\npomnet/uwb, pomnet/occupancy, "
                      "pomnet/detections, pomnet/status)",
                      [&o](const std::string& v) {
                        o.topics = record::split_list(v);
                        if (o.topics.empty()) return Status::error("empty list");
                        for (const auto& t : o.topics) {
                          bool known = false;
                          for (const auto& info : record::all_topics()) known |= info.topic == t;
                          if (!known) return Status::error("unknown topic \"" + t + "\"");
                        }
                        return Status::ok_status();
                      });
  options::add_list(app, "--rooms", "r1,r2|*", o.rooms, "rooms (DDS partitions pomnet.room.<id>) to record");
  options::add_parsed(
      app, "--compression", "C", "zstd, lz4 or none, per chunk",
      [&o](const std::string& v) {
        auto c = mcap::parse_compression(v);
        if (!c) return Status::error("expected zstd, lz4 or none, got \"" + v + "\"");
        o.compression = *c;
        return Status::ok_status();
      },
      "zstd");
  const auto scaled = [](auto& target, double scale) {
    return [&target, scale](const std::string& v) {
      std::string t = v;
      if (auto e = options::positive()(t); !e.empty()) return Status::error(e);
      target = static_cast<std::remove_reference_t<decltype(target)>>(std::stod(v) * scale);
      return Status::ok_status();
    };
  };
  options::add_parsed(app, "--chunk-size", "KB", "uncompressed chunk size", scaled(o.chunk_size, 1024),
                      std::to_string(o.chunk_size / 1024));
  options::add_parsed(
      app, "--chunk-duration", "S",
      "also end a chunk once it holds S seconds of messages, and\n"
      "sync the file then: a recorder killed (or a power cut) loses at most\n"
      "about S seconds; 0 = only by size",
      [&o](const std::string& v) {
        auto s = options::seconds_from_text(v);
        if (!s || *s < 0) return Status::error("expected seconds >= 0, got \"" + v + "\"");
        o.chunk_duration_ns = seconds_to_ns(*s);
        return Status::ok_status();
      },
      "1");
  options::add_parsed(app, "--split-size", "MB", "start a new file when this one reaches MB (default: never)",
                      scaled(o.split_bytes, 1024.0 * 1024.0));
  options::add_parsed(
      app, "--split-duration", "S", "start a new file every S seconds of log time (default: never)",
      [&o](const std::string& v) {
        auto s = options::seconds_from_text(v);
        if (!s || !(*s > 0)) return Status::error("expected seconds > 0, got \"" + v + "\"");
        o.split_ns = seconds_to_ns(*s);
        return Status::ok_status();
      });
  options::add_seconds(app, "--duration", o.duration_s, "stop after S seconds (default: until SIGINT/SIGTERM)",
                       1e-9, 1e9);
  options::add_parsed(app, "--queue-size", "MB",
                      "memory for samples waiting to be written;\nbeyond it samples are dropped and counted",
                      scaled(o.queue_bytes, 1024.0 * 1024.0), std::to_string(o.queue_bytes >> 20));
  app.add_flag("--foxglove", o.foxglove,
               "also write Foxglove view channels (protobuf): foxglove.Grid on\n" + std::string(record::kGridTopic) +
                   " per occupancy map, foxglove.SceneUpdate on\n" + std::string(record::kSceneTopic) +
                   " per detections (a cylinder and a tag label\nper person), per room");
  app.add_flag("--quiet", o.quiet, "no progress line");
  dds::add_participant_options(app, o.dds);
}

struct Item {
  const record::TopicInfo* topic;
  std::string room;
  std::uint64_t log_time;
  std::uint64_t publish_time;
  std::string cdr;
};

// Bounded by bytes; push never blocks the DDS thread.
class Queue {
 public:
  explicit Queue(std::size_t max_bytes) : max_bytes_(max_bytes) {}
  bool push(Item item) {
    std::lock_guard lock(mutex_);
    const std::size_t n = item.cdr.size() + sizeof(Item);
    if (bytes_ + n > max_bytes_) return false;
    bytes_ += n;
    items_.push_back(std::move(item));
    cv_.notify_one();
    return true;
  }
  // Waits up to timeout; moves every waiting item into out.
  void pop_all(std::deque<Item>& out, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    cv_.wait_for(lock, timeout, [&] { return !items_.empty(); });
    out.swap(items_);
    bytes_ = 0;
  }
  std::size_t size() {
    std::lock_guard lock(mutex_);
    return items_.size();
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Item> items_;
  std::size_t bytes_ = 0;
  std::size_t max_bytes_;
};

// The current output file, split by size or duration.
class Output {
 public:
  explicit Output(const Options& o) : options_(o) {}
  Status write(const Item& item) {
    if (!writer_ || should_split(item)) {
      if (auto s = close_current(); !s.ok()) return s;
      if (auto s = open_next(item.log_time); !s.ok()) return s;
    }
    const std::string key = std::string(item.topic->topic) + "|" + item.room;
    auto it = channels_.find(key);
    if (it == channels_.end()) it = channels_.emplace(key, add_channel(*item.topic, item.room)).first;
    auto& ch = it->second;
    const Status s = writer_->write(ch.id, ch.sequence++, item.log_time, item.publish_time,
                                    reinterpret_cast<const std::uint8_t*>(item.cdr.data()), item.cdr.size());
    if (s.ok()) bytes_ += item.cdr.size();
    if (!s.ok() || !options_.foxglove) return s;
    return write_foxglove(item);
  }
  std::uint64_t foxglove_errors() const { return foxglove_errors_; }
  Status close_current() {
    if (!writer_) return {};
    Status s = writer_->close();
    total_messages_ += writer_->messages_on_disk();
    const Status c = sink_.close();
    if (s.ok()) s = c;
    writer_.reset();
    channels_.clear();
    schemas_.clear();
    return s;
  }
  // Ends the open chunk when it holds chunk_duration of messages by `now`
  // (log time), for when samples stop coming.
  Status flush_old_chunk(std::uint64_t now) { return writer_ ? writer_->flush_chunk_older_than_duration(now) : Status{}; }
  // Call open_if_none() at start so that an idle recording still leaves a file.
  Status open_if_none(std::uint64_t now) { return writer_ ? Status{} : open_next(now); }
  const std::vector<std::string>& files() const { return files_; }
  std::uint64_t messages() const { return total_messages_ + (writer_ ? writer_->message_count() : 0); }
  std::uint64_t payload_bytes() const { return bytes_; }

 private:
  struct ChannelState {
    std::uint16_t id;
    std::uint32_t sequence = 0;
  };
  // The Foxglove view of an occupancy map or detections sample, on its own
  // protobuf channel (same log and publish time).
  Status write_foxglove(const Item& item) {
    std::string bytes;
    std::string_view schema, topic;
    if (item.topic->topic == dds::kOccupancyTopic) {
      pomnet::OccupancyMap m;
      if (!record::from_cdr(item.cdr, m)) return ++foxglove_errors_, Status{};
      bytes = record::to_foxglove_grid(m);
      schema = record::kGridSchemaName;
      topic = record::kGridTopic;
    } else if (item.topic->topic == dds::kDetectionsTopic) {
      pomnet::Detections d;
      if (!record::from_cdr(item.cdr, d)) return ++foxglove_errors_, Status{};
      bytes = record::to_foxglove_scene_update(d);
      schema = record::kSceneUpdateSchemaName;
      topic = record::kSceneTopic;
    } else {
      return {};
    }
    const std::string key = "foxglove|" + std::string(topic) + "|" + item.room;
    auto it = channels_.find(key);
    if (it == channels_.end()) {
      auto sit = schemas_.find(std::string(schema));
      if (sit == schemas_.end()) {
        const auto id = writer_->add_schema(
            mcap::Schema{0, std::string(schema), "protobuf", record::foxglove_descriptor_set(schema)});
        sit = schemas_.emplace(std::string(schema), id).first;
      }
      std::map<std::string, std::string> meta{{"room", item.room}, {"view_of", std::string(item.topic->topic)}};
      const auto id = writer_->add_channel(mcap::Channel{0, sit->second, std::string(topic), "protobuf", meta});
      it = channels_.emplace(key, ChannelState{id}).first;
    }
    auto& ch = it->second;
    return writer_->write(ch.id, ch.sequence++, item.log_time, item.publish_time,
                          reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  }
  bool should_split(const Item& item) const {
    if (options_.split_bytes > 0 && writer_->bytes_written() >= options_.split_bytes) return true;
    if (options_.split_ns > 0 && item.log_time >= file_start_ + static_cast<std::uint64_t>(options_.split_ns))
      return true;
    return false;
  }
  std::string path_for(std::size_t index) const {
    if (options_.split_bytes == 0 && options_.split_ns == 0) return options_.out;
    std::string stem = options_.out;
    if (stem.size() > 5 && stem.substr(stem.size() - 5) == ".mcap") stem.resize(stem.size() - 5);
    char buf[16];
    std::snprintf(buf, sizeof buf, "_%03zu.mcap", index);
    return stem + buf;
  }
  Status open_next(std::uint64_t start) {
    const std::string path = path_for(files_.size());
    if (auto s = sink_.open(path); !s.ok()) return s;
    files_.push_back(path);
    mcap::WriterOptions wo;
    wo.compression = options_.compression;
    wo.chunk_size = options_.chunk_size;
    wo.chunk_duration_ns = static_cast<std::uint64_t>(options_.chunk_duration_ns);
    wo.library = "pomnet record";
    writer_ = std::make_unique<mcap::Writer>(sink_, wo);
    file_start_ = start;
    return writer_->status();
  }
  ChannelState add_channel(const record::TopicInfo& topic, const std::string& room) {
    auto sit = schemas_.find(std::string(topic.type_name));
    if (sit == schemas_.end()) {
      const auto id = writer_->add_schema(mcap::Schema{0, std::string(topic.type_name), "omgidl",
                                                       std::string(record::idl_schema(topic.type_name))});
      sit = schemas_.emplace(std::string(topic.type_name), id).first;
    }
    std::map<std::string, std::string> meta{
        {"topic", std::string(topic.topic)},
        {"qos", std::string(record::qos_class_name(topic.qos))},
        {"partition", topic.qos == dds::QosClass::kStatus ? "" : dds::partition_for_room(room)},
        {"room", room}};
    const auto id = writer_->add_channel(mcap::Channel{0, sit->second, std::string(topic.topic), "cdr", meta});
    return ChannelState{id};
  }

  const Options& options_;
  mcap::FileSink sink_;
  std::unique_ptr<mcap::Writer> writer_;
  std::map<std::string, ChannelState> channels_;
  std::map<std::string, std::uint16_t> schemas_;
  std::vector<std::string> files_;
  std::uint64_t file_start_ = 0;
  std::uint64_t total_messages_ = 0;
  std::uint64_t bytes_ = 0;
  std::uint64_t foxglove_errors_ = 0;
};

const record::TopicInfo& topic_info(std::string_view topic) {
  for (const auto& t : record::all_topics())
    if (t.topic == topic) return t;
  throw std::logic_error("unknown topic");
}

bool wanted(const Options& o, std::string_view topic) {
  for (const auto& t : o.topics)
    if (t == topic) return true;
  return false;
}

struct Counters {
  dds::StatusCounter& received;
  dds::StatusCounter& dropped;
  dds::StatusCounter& serialize_errors;
};

template <typename T>
std::unique_ptr<dds::ReaderBase> subscribe(dds::Participant& participant, const Options& o, Queue& queue,
                                           Counters& counters) {
  const record::TopicInfo* info = &topic_info(dds::TopicTraits<T>::topic);
  return record::subscribe_topic<T>(participant, o.rooms, [info, &queue, &counters](const T& sample) {
    const auto now = static_cast<std::uint64_t>(SystemClock::instance().now_ns());
    Item item{info, record::sample_room(sample), now, static_cast<std::uint64_t>(record::sample_time(sample)),
              record::to_cdr(sample)};
    counters.received.inc();
    if (item.cdr.empty()) {
      counters.serialize_errors.inc();
      return;
    }
    if (!queue.push(std::move(item))) counters.dropped.inc();
  });
}

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

}  // namespace

int run_record(int argc, char** argv) {
  Options opts;
  {
    CLI::App app{kRecordDescription, "pomnet record"};
    add_options(app, opts);
    if (const auto code = options::parse(app, argc, argv)) return *code;
  }
  if (opts.out.empty()) opts.out = default_out();
  if (opts.topics.empty())
    for (const auto& info : record::all_topics()) opts.topics.emplace_back(info.topic);
  auto& stop = dds::ShutdownSignal::install();
  dds::StatusRegistry registry("recording");
  Counters counters{registry.counter("received"), registry.counter("dropped_queue_full"),
                    registry.counter("serialize_errors")};
  auto& written = registry.counter("recorded");
  auto& write_errors = registry.counter("write_errors");
  Queue queue(opts.queue_bytes);
  Output output(opts);
  if (auto s = output.open_if_none(static_cast<std::uint64_t>(SystemClock::instance().now_ns())); !s.ok()) {
    std::fprintf(stderr, "pomnet record: %s\n", s.message.c_str());
    return 1;
  }
  std::string write_error;
  std::uint64_t dds_lost = 0;
  try {
    if (opts.dds.name.empty()) opts.dds.name = "pomnet-record";
    dds::Participant participant(opts.dds);
    dds::StatusReporterOptions so;
    so.node = "recorder/" + host_name();
    so.kind = "recorder";
    so.rate_counter = "recorded";
    dds::StatusReporter reporter(participant, registry, so);
    std::vector<std::unique_ptr<dds::ReaderBase>> readers;
    if (wanted(opts, dds::kSilhouettesTopic))
      readers.push_back(subscribe<pomnet::Silhouette>(participant, opts, queue, counters));
    if (wanted(opts, dds::kUwbTopic)) readers.push_back(subscribe<pomnet::UwbReading>(participant, opts, queue, counters));
    if (wanted(opts, dds::kOccupancyTopic))
      readers.push_back(subscribe<pomnet::OccupancyMap>(participant, opts, queue, counters));
    if (wanted(opts, dds::kDetectionsTopic))
      readers.push_back(subscribe<pomnet::Detections>(participant, opts, queue, counters));
    if (wanted(opts, dds::kTracksTopic)) readers.push_back(subscribe<pomnet::Tracks>(participant, opts, queue, counters));
    if (wanted(opts, dds::kStatusTopic))
      readers.push_back(subscribe<pomnet::NodeStatus>(participant, opts, queue, counters));
    reporter.start();
    std::fprintf(stderr, "pomnet record: recording %zu topic(s), rooms %s, to %s (domain %d)\n", readers.size(),
                 [&] {
                   std::string r;
                   for (const auto& x : opts.rooms) r += (r.empty() ? "" : ",") + x;
                   return r;
                 }()
                     .c_str(),
                 output.files().front().c_str(), participant.domain_id());

    const auto t0 = std::chrono::steady_clock::now();
    auto last_print = t0;
    std::deque<Item> batch;
    bool stopping = false;
    while (true) {
      queue.pop_all(batch, std::chrono::milliseconds(50));
      for (auto& item : batch) {
        if (!write_error.empty()) break;
        if (auto s = output.write(item); !s.ok()) {
          write_error = s.message;
          write_errors.inc();
          registry.add_error(s.message);
          break;
        }
        written.inc();
      }
      batch.clear();
      if (write_error.empty()) {
        if (auto s = output.flush_old_chunk(static_cast<std::uint64_t>(SystemClock::instance().now_ns())); !s.ok()) {
          write_error = s.message;
          write_errors.inc();
          registry.add_error(s.message);
        }
      }
      if (!write_error.empty() || stopping) break;
      const auto now = std::chrono::steady_clock::now();
      if (stop.stop_requested() ||
          (opts.duration_s > 0 && now - t0 >= std::chrono::duration<double>(opts.duration_s))) {
        for (const auto& r : readers) dds_lost += r->lost();
        readers.clear();  // no more samples; drain what is queued, then end
        stopping = true;
        continue;
      }
      if (!opts.quiet && now - last_print >= std::chrono::seconds(1)) {
        last_print = now;
        std::fprintf(stderr, "\r%.0f s  %llu messages  %.1f MB  dropped %llu ",
                     std::chrono::duration<double>(now - t0).count(),
                     static_cast<unsigned long long>(output.messages()), output.payload_bytes() / 1e6,
                     static_cast<unsigned long long>(counters.dropped.value()));
      }
    }
    for (const auto& r : readers) dds_lost += r->lost();  // after a write error
    registry.set_state(write_error.empty() ? "stopped" : "failed");
    reporter.stop();
  } catch (const std::exception& e) {
    (void)output.close_current();
    std::fprintf(stderr, "pomnet record: %s\n", e.what());
    return 1;
  }
  const Status closed = output.close_current();
  if (write_error.empty() && !closed.ok()) write_error = closed.message;
  if (!opts.quiet) std::fprintf(stderr, "\n");
  std::string files;
  for (const auto& f : output.files()) files += (files.empty() ? "" : ", ") + f;
  std::fprintf(stderr,
               "pomnet record: %llu messages written to %s; received %llu, dropped (queue full) %llu, "
               "lost in DDS %llu, serialize errors %llu\n",
               static_cast<unsigned long long>(written.value()), files.c_str(),
               static_cast<unsigned long long>(counters.received.value()),
               static_cast<unsigned long long>(counters.dropped.value()),
               static_cast<unsigned long long>(dds_lost),
               static_cast<unsigned long long>(counters.serialize_errors.value()));
  if (!write_error.empty()) {
    std::fprintf(stderr, "pomnet record: write failed, recording stopped: %s (the file was ended and stays readable)\n",
                 write_error.c_str());
    return 1;
  }
  return 0;
}

}  // namespace pomnet::tools
