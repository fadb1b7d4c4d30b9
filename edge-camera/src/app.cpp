#include "pomnet/edge_camera/app.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include <spdlog/spdlog.h>

#include "pomnet/config/room.hpp"
#include "pomnet/dds/logging.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/shutdown.hpp"
#include "pomnet/dds/status_reporter.hpp"
#include "pomnet/edge_camera/dds_sink.hpp"
#include "pomnet/edge_camera/debug_writer.hpp"
#include "pomnet/edge_camera/runner.hpp"
#include "pomnet/geometry/camera_model.hpp"

namespace pomnet::edge_camera {
namespace {

void fail_line(const std::string& message) {
  std::fprintf(stderr, "pomnet-edge-camera: %s\n", message.c_str());
  std::fflush(stderr);
}

const config::Camera* find_camera(const config::Room& room, const std::string& id) {
  for (const config::Camera& c : room.cameras()) {
    if (c.id() == id) return &c;
  }
  return nullptr;
}

}  // namespace

int run_app(const AppOptions& options) {
  dds::init_logging("edge-camera", dds::parse_log_level(options.log_level).value_or(spdlog::level::info));
  auto room = config::load_room(options.room_file);
  if (!room) {
    fail_line(room.error());
    return kExitConfig;
  }
  const config::Camera* camera_config = find_camera(*room, options.camera_id);
  if (camera_config == nullptr) {
    std::string ids;
    for (const config::Camera& c : room->cameras()) ids += (ids.empty() ? "" : ", ") + c.id();
    fail_line("--camera \"" + options.camera_id + "\": no such camera in " + options.room_file +
              " (room \"" + room->id() + "\" has: " + ids + ")");
    return kExitConfig;
  }
  auto camera = geometry::CameraModel::from_config(*camera_config);
  if (!camera) {
    fail_line(options.room_file + ": " + camera.error());
    return kExitConfig;
  }
  auto pipeline = Pipeline::create(*camera, options.pipeline);
  if (!pipeline) {
    fail_line(pipeline.error());
    return kExitUsage;
  }

  SystemClock& clock = SystemClock::instance();
  SourceOptions source_options;
  source_options.start_time_ns = options.start_time_ns.value_or(clock.now_ns());
  source_options.fps = options.fps;
  source_options.fallback_fps = camera_config->fps() > 0 ? camera_config->fps() : 25.0;
  std::unique_ptr<FrameSource> source = make_source(options.source_spec, source_options, clock);
  if (Status s = source->open(); !s) {
    fail_line(s.message);
    return kExitSource;
  }
  const std::string room_id = room->id();
  const std::string node = options.node_name.empty() ? "edge-camera/" + room_id + "/" + options.camera_id
                                                     : options.node_name;
  // Handlers first: a SIGTERM after the line below is a clean stop (tests wait for it).
  dds::ShutdownSignal& signal = dds::ShutdownSignal::install();
  spdlog::info("{}: {} -> room {} camera {}, image {}x{}, view {}x{}, front end {}, {} at {} size, {:.3g} fps",
               node, source->describe(), room_id, options.camera_id, camera->image_width(), camera->image_height(),
               camera->view_width(), camera->view_height(), to_string(options.pipeline.front_end),
               to_string(options.pipeline.subtractor),
               to_string(options.pipeline.processing_size), source->fps());

  RunStats stats(clock);
  dds::StatusRegistry registry;
  RegistryBridge bridge(registry);
  std::optional<dds::Participant> participant;
  std::unique_ptr<DdsSilhouetteSink> dds_sink;
  std::unique_ptr<dds::StatusReporter> reporter;
  std::unique_ptr<DebugWriter> debug;
  std::vector<FrameSink*> sinks;
  try {
    if (!options.write_masks.empty() || !options.write_overlay.empty()) {
      debug = std::make_unique<DebugWriter>(DebugWriterOptions{options.write_masks, options.write_overlay});
      sinks.push_back(debug.get());
    }
    if (!options.no_publish) {
      dds::ParticipantOptions po;
      po.domain_id = options.domain_id;
      po.profile_file = options.profile_file;
      po.profile_name = options.profile_name;
      po.name = node;
      participant.emplace(po);
      dds_sink = std::make_unique<DdsSilhouetteSink>(*participant, room_id, options.camera_id);
      sinks.push_back(dds_sink.get());
      bridge.update(stats.snapshot(source->live()));
      reporter = std::make_unique<dds::StatusReporter>(
          *participant, registry,
          dds::StatusReporterOptions{.node = node,
                                     .kind = "edge-camera",
                                     .room = room_id,
                                     .period = std::chrono::milliseconds(1000),
                                     .rate_counter = "published",
                                     .partitions = {}});
      reporter->start();
    }
  } catch (const std::exception& e) {
    fail_line(e.what());
    return kExitRuntime;
  }

  RunnerOptions runner_options;
  runner_options.max_frames = options.once;
  runner_options.rate = options.rate;
  runner_options.pace_start_ns = options.start_time_ns;
  runner_options.reconnect_max_ns = seconds_to_ns(options.reconnect_max_s);
  Runner runner(*source, *pipeline, sinks, clock, stats, runner_options);
  std::atomic<bool> stop{false};
  std::promise<RunOutcome> done;
  std::future<RunOutcome> outcome = done.get_future();
  std::thread worker([&] {
    try {
      done.set_value(runner.run(stop));
    } catch (...) {
      done.set_exception(std::current_exception());
    }
  });

  // Status every 100 ms into the registry; the reporter sends it each second.
  bool finished = false;
  while (!finished) {
    finished = outcome.wait_for(std::chrono::milliseconds(0)) == std::future_status::ready;
    if (!finished && signal.wait_for(std::chrono::milliseconds(100))) break;
    bridge.update(stats.snapshot(source->live()));
  }
  int code = kExitOk;
  bool joined = finished;
  if (!finished) {
    spdlog::info("{}: signal {}, stopping", node, signal.signal_number());
    stop.store(true);
    // The loop checks the flag every frame and every 100 ms of waiting; a
    // live source blocked in a read may take longer: do not wait for it.
    joined = outcome.wait_for(std::chrono::milliseconds(600)) == std::future_status::ready;
  }
  if (joined) {
    worker.join();
    try {
      const RunOutcome result = outcome.get();
      spdlog::info("{}: {}", node,
                   result == RunOutcome::kSourceEnded  ? "source ended"
                   : result == RunOutcome::kFrameLimit ? "--once frames done"
                                                       : "stopped");
    } catch (const std::exception& e) {
      fail_line(std::string("frame loop failed: ") + e.what());
      code = kExitRuntime;
    }
  }
  const StatsSnapshot last = stats.snapshot(source->live());
  bridge.update(last);
  spdlog::info("{}: frames in {}, published {}, warm-up {}, dropped {}, lighting changes {}, processing p50 {:.2f} "
               "ms p99 {:.2f} ms",
               node, last.frames_in, last.published, last.warmup, last.dropped_total(), last.lighting_changes,
               last.processing_ms_p50, last.processing_ms_p99);
  if (dds_sink) dds_sink->close();
  if (reporter) reporter->stop();  // the last heartbeat, state "stopped", acknowledged
  reporter.reset();
  dds_sink.reset();
  participant.reset();
  if (!joined) {
    // The worker is stuck in the source; the participant is gone, nothing
    // else needs an orderly end.
    spdlog::warn("{}: source did not return within 0.6 s; exiting without it", node);
    spdlog::shutdown();
    std::fflush(nullptr);
    std::_Exit(code);
  }
  return code;
}

}  // namespace pomnet::edge_camera
