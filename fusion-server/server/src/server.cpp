#include "pomnet/fusion/server.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>
#include <variant>

#include "Detections.h"
#include "OccupancyMap.h"
#include "Silhouette.h"
#include "UwbReading.h"
#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/partition.hpp"
#include "pomnet/dds/status_reporter.hpp"
#include "pomnet/fusion/convert.hpp"

namespace pomnet::fusion {
namespace {

// Percentiles over the most recent samples, for the heartbeat's gauges.
class RecentSamples {
 public:
  void add(double v) {
    if (values_.size() < kKeep) {
      values_.push_back(v);
    } else {
      values_[next_] = v;
      next_ = (next_ + 1) % kKeep;
    }
  }
  double percentile(double p) const {
    if (values_.empty()) return 0;
    std::vector<double> sorted = values_;
    const auto k = static_cast<std::size_t>(p * static_cast<double>(sorted.size() - 1) + 0.5);
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k), sorted.end());
    return sorted[k];
  }

 private:
  static constexpr std::size_t kKeep = 250;  // ten seconds at 25 fps
  std::vector<double> values_;
  std::size_t next_ = 0;
};

}  // namespace

class FusionServer::Room {
 public:
  using Sample = std::variant<pomnet::Silhouette, pomnet::UwbReading>;
  struct Input {
    Sample sample;
    TimeNs arrival_ns;  // when the DDS listener handed it over
  };

  Room(dds::Participant& participant, const config::Room& room, const ServerOptions& options,
       Clock& clock)
      : options_(options),
        clock_(clock),
        fusion_(make_fusion(room, status_, options.fusion)),
        occupancy_(participant, {.partitions = {dds::partition_for_room(room.id())},
                                 .qos = dds::with_ownership_strength(dds::default_writer_qos<pomnet::OccupancyMap>(),
                                                                     options.ownership_strength)}),
        detections_(participant, {.partitions = {dds::partition_for_room(room.id())},
                                  .qos = dds::with_ownership_strength(dds::default_writer_qos<pomnet::Detections>(),
                                                                      options.ownership_strength)}),
        tracks_(participant, {.partitions = {dds::partition_for_room(room.id())},
                              .qos = dds::with_ownership_strength(dds::default_writer_qos<pomnet::Tracks>(),
                                                                  options.ownership_strength)}),
        reporter_(participant, status_,
                  {.node = options.node_prefix + "/" + room.id(),
                   .kind = "fusion-server",
                   .room = room.id(),
                   .period = options.status_period,
                   .rate_counter = "sets_published",
                   .partitions = {}},
                  clock) {
    last_arrival_.assign(fusion_->cameras().size(), clock_.now_ns());
    arrival_ms_.resize(fusion_->cameras().size());
    for (const char* name : {"sets_published", "dropped_queue_full", "publish_failed"})
      status_.counter(name);
    // The POM kernels the solver runs, in a gauge's name (pomnet doctor shows it).
    status_.gauge(std::string("pom_kernels.") + pom::kernel_target_name(pom::kernel_target_for(options.fusion.solver)))
        .set(1);
    status_.set_state("running");
  }

  ~Room() { stop(); }

  const std::string& id() const { return fusion_->room().id(); }
  const dds::StatusRegistry& status() const { return status_; }
  std::uint64_t published() const { return status_.counter_value("sets_published"); }

  void start() {
    reporter_.start();
    worker_ = std::thread([this] { run(); });
  }

  void stop() {
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return;
      stopping_ = true;
    }
    cv_.notify_all();
    if (worker_.joinable()) worker_.join();
    status_.set_state("stopped");
    reporter_.stop();
  }

  // From a DDS listener thread: copy into the queue and wake the worker.
  void push(Sample sample) {
    Input input{std::move(sample), clock_.now_ns()};
    {
      std::lock_guard lock(mutex_);
      if (queue_.size() >= options_.queue_limit) {
        queue_.pop_front();
        status_.counter("dropped_queue_full").inc();
      }
      queue_.push_back(std::move(input));
      status_.set_queue_depth(queue_.size());
    }
    cv_.notify_one();
  }

 private:
  static std::unique_ptr<RoomFusion> make_fusion(const config::Room& room, dds::StatusRegistry& status,
                                                 const FusionOptions& options) {
    auto fusion = RoomFusion::create(room, status, options);
    if (!fusion) throw std::runtime_error(fusion.error());
    return std::move(fusion).value();
  }

  void run() {
    std::deque<Input> batch;
    for (;;) {
      bool stopping = false;
      {
        std::unique_lock lock(mutex_);
        const auto deadline = fusion_->next_deadline();
        auto ready = [&] { return stopping_ || !queue_.empty(); };
        if (deadline) {
          const auto wait = std::chrono::nanoseconds(std::max<TimeNs>(0, *deadline - clock_.now_ns()));
          cv_.wait_for(lock, wait, ready);
        } else {
          cv_.wait_for(lock, std::chrono::milliseconds(200), ready);
        }
        batch.swap(queue_);
        status_.set_queue_depth(0);
        stopping = stopping_;
      }
      for (auto& input : batch) feed(input);
      batch.clear();
      const TimeNs now = clock_.now_ns();
      // Live: when solving falls behind, a set that waited longer than
      // max_wait while a newer one is ready is skipped (and counted), so
      // that latency stays bounded.
      const TimeNs max_wait = std::chrono::nanoseconds(options_.max_wait).count();
      for (auto& result : fusion_->poll(now, max_wait)) publish(result);
      report_state(now);
      if (stopping) break;
    }
    for (auto& result : fusion_->flush()) publish(result);  // the sets in hand
  }

  void feed(const Input& input) {
    if (const auto* s = std::get_if<pomnet::Silhouette>(&input.sample)) {
      if (fusion_->add_silhouette(from_idl(*s), input.arrival_ns)) {
        const auto& cams = fusion_->cameras();
        const auto c = static_cast<std::size_t>(std::find(cams.begin(), cams.end(), s->camera()) - cams.begin());
        last_arrival_[c] = input.arrival_ns;
        arrival_ms_[c].add(static_cast<double>(input.arrival_ns - s->capture_time_ns()) / 1e6);
      }
    } else {
      fusion_->add_uwb(from_idl(std::get<pomnet::UwbReading>(input.sample)), input.arrival_ns);
    }
  }

  void publish(const SetResult& result) {
    const TimeNs publish_start = clock_.now_ns();
    const auto map = to_occupancy_map(id(), fusion_->grid(), result);
    const TimeNs now = clock_.now_ns();
    const auto detections = to_detections(id(), result, now);
    const bool map_ok = occupancy_.write(map);
    const bool detections_ok = detections_.write(detections);
    const bool tracks_ok = tracks_.write(to_tracks(id(), result, now));
    const bool ok = map_ok && detections_ok && tracks_ok;
    status_.counter(ok ? "sets_published" : "publish_failed").inc();
    latency_ms_.add(static_cast<double>(detections.latency_ns()) / 1e6);
    status_.gauge("latency_ms_p50").set(latency_ms_.percentile(0.5));
    status_.gauge("latency_ms_p99").set(latency_ms_.percentile(0.99));
    solve_ms_.add(static_cast<double>(result.solve_cpu_ns) / 1e6);
    status_.gauge("solve_cpu_ms_p50").set(solve_ms_.percentile(0.5));
    status_.gauge("solve_cpu_ms_p99").set(solve_ms_.percentile(0.99));
    status_.gauge("iterations").set(result.iterations);
    status_.gauge("cameras_used").set(static_cast<double>(result.cameras_used.size()));
    status_.gauge("detections").set(static_cast<double>(result.detections.size()));
    report_stages(result, publish_start, clock_.now_ns());
  }

  // Where capture-to-publish goes, p50 and p99 of each stage over the last
  // sets: capture to the set's last arrival (edge processing and DDS), the
  // set's wait (for a missing camera's deadline), queueing for the solver
  // (waking, earlier sets), the solve, and the writes. Also each camera's own
  // capture-to-arrival.
  void report_stages(const SetResult& r, TimeNs publish_start, TimeNs publish_end) {
    const TimeNs solve_start = publish_start - r.solve_wall_ns;
    const std::pair<const char*, TimeNs> stages[] = {
        {"transit", r.last_arrival_ns - r.latest_capture_ns},
        {"set_wait", r.ready_ns - r.last_arrival_ns},
        {"queue", solve_start - r.ready_ns},
        {"solve", r.solve_wall_ns},
        {"publish", publish_end - publish_start},
    };
    for (std::size_t i = 0; i < std::size(stages); ++i) {
      stage_ms_[i].add(static_cast<double>(stages[i].second) / 1e6);
      status_.gauge(std::string("stage_ms_p50.") + stages[i].first).set(stage_ms_[i].percentile(0.5));
      status_.gauge(std::string("stage_ms_p99.") + stages[i].first).set(stage_ms_[i].percentile(0.99));
    }
    const auto& cams = fusion_->cameras();
    for (std::size_t c = 0; c < cams.size(); ++c)
      status_.gauge("arrival_ms_p99." + cams[c]).set(arrival_ms_[c].percentile(0.99));
  }

  // A camera silent for longer than options_.silence, and a source whose
  // clock is off from the room's, show in the state.
  void report_state(TimeNs now) {
    std::string silent;
    const auto& cams = fusion_->cameras();
    for (std::size_t c = 0; c < cams.size(); ++c) {
      const double age = ns_to_seconds(now - last_arrival_[c]);
      status_.gauge("camera_silence_s." + cams[c]).set(age);
      if (age * 1000.0 > static_cast<double>(options_.silence.count()))
        silent += (silent.empty() ? "" : ",") + cams[c];
    }
    std::string problems = silent.empty() ? "" : "silent cameras " + silent;
    if (const std::string clocks = fusion_->clock_problems(); !clocks.empty())
      problems += (problems.empty() ? "clock: " : "; clock: ") + clocks;
    const std::string state = problems.empty() ? "running" : "degraded: " + problems;
    if (state != last_state_) {
      status_.set_state(state);
      if (!silent.empty() && last_state_.find("silent cameras " + silent) == std::string::npos)
        status_.add_error("room '" + id() + "': silent cameras " + silent);
      last_state_ = state;
    }
  }

  const ServerOptions& options_;
  Clock& clock_;
  dds::StatusRegistry status_;
  std::unique_ptr<RoomFusion> fusion_;
  dds::Writer<pomnet::OccupancyMap> occupancy_;
  dds::Writer<pomnet::Detections> detections_;
  dds::Writer<pomnet::Tracks> tracks_;
  dds::StatusReporter reporter_;
  std::vector<TimeNs> last_arrival_;
  RecentSamples latency_ms_;
  RecentSamples solve_ms_;
  RecentSamples stage_ms_[5];            // report_stages' stages, in its order
  std::vector<RecentSamples> arrival_ms_;  // per camera: capture to arrival
  std::string last_state_ = "running";

  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Input> queue_;
  bool stopping_ = false;
  std::thread worker_;
};

// The two readers, shared by all rooms; they dispatch by the sample's room.
class FusionServer::Inputs {
 public:
  Inputs(dds::Participant& participant, std::vector<std::unique_ptr<Room>>& rooms,
         dds::StatusCounter& ignored)
      : rooms_(rooms),
        ignored_(ignored),
        silhouettes_(participant, {.partitions = partitions(rooms), .qos = {}},
                     [this](const pomnet::Silhouette& s) { dispatch(s.room(), s); }),
        uwb_(participant, {.partitions = partitions(rooms), .qos = {}},
             [this](const pomnet::UwbReading& r) { dispatch(r.room(), r); }) {}

 private:
  static std::vector<std::string> partitions(const std::vector<std::unique_ptr<Room>>& rooms) {
    std::vector<std::string> ids;
    for (const auto& r : rooms) ids.push_back(r->id());
    return dds::partitions_for_rooms(ids);
  }

  template <typename Sample>
  void dispatch(const std::string& room, const Sample& sample) {
    for (auto& r : rooms_) {
      if (r->id() == room) {
        r->push(sample);
        return;
      }
    }
    ignored_.inc();  // a room this server does not serve
  }

  std::vector<std::unique_ptr<Room>>& rooms_;
  dds::StatusCounter& ignored_;
  dds::Reader<pomnet::Silhouette> silhouettes_;
  dds::Reader<pomnet::UwbReading> uwb_;
};

FusionServer::FusionServer(dds::Participant& participant, const std::vector<config::Room>& rooms,
                           ServerOptions options, Clock& clock)
    : options_(std::move(options)) {
  for (const auto& room : rooms) {
    try {
      rooms_.push_back(std::make_unique<Room>(participant, room, options_, clock));
    } catch (const std::exception& e) {
      throw std::runtime_error("room '" + room.id() + "': " + e.what());
    }
  }
  status_.set_state("running");
  reporter_ = std::make_unique<dds::StatusReporter>(
      participant, status_,
      dds::StatusReporterOptions{.node = options_.node_prefix,
                                 .kind = "fusion-server",
                                 .room = {},
                                 .period = options_.status_period,
                                 .rate_counter = {},
                                 .partitions = {}},
      clock);
  status_.gauge("rooms").set(static_cast<double>(rooms_.size()));
  inputs_ = std::make_unique<Inputs>(participant, rooms_, status_.counter("ignored_other_room"));
}

FusionServer::~FusionServer() { stop(); }

void FusionServer::start() {
  for (auto& r : rooms_) r->start();
  reporter_->start();
}

void FusionServer::stop() {
  inputs_.reset();  // no more input
  for (auto& r : rooms_) r->stop();
  status_.set_state("stopped");
  if (reporter_) reporter_->stop();
}

std::size_t FusionServer::room_count() const { return rooms_.size(); }

const dds::StatusRegistry& FusionServer::room_status(std::size_t i) const { return rooms_.at(i)->status(); }

std::uint64_t FusionServer::sets_published() const {
  std::uint64_t n = 0;
  for (const auto& r : rooms_) n += r->published();
  return n;
}

}  // namespace pomnet::fusion
