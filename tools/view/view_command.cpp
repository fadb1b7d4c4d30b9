// pomnet view: the rooms live over the Foxglove WebSocket protocol and as a
// web page (see --help, README "pomnet view", bridge.hpp for the channels).
//
// Threads: Fast DDS listener threads hand samples to the Bridge, which
// converts them (only for channels someone subscribes to) and queues them per
// client without ever waiting; the WsServer thread sends them as each
// socket can take more. The main thread waits for SIGINT/SIGTERM and sends
// the camera states at 2 Hz.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "pomnet/config/room.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/shutdown.hpp"
#include "pomnet/dds/status_reporter.hpp"
#include "pomnet/record/record_common.hpp"
#include "pomnet/tools/commands.hpp"
#include "pomnet/view/bridge.hpp"
#include "pomnet/view/view_json.hpp"
#include "pomnet/view/view_options.hpp"
#include "pomnet/view/web_files.hpp"
#include "pomnet/view/ws_server.hpp"

namespace pomnet::tools {
namespace {

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

std::string url_host(const std::string& address) {
  return address.find(':') != std::string::npos ? "[" + address + "]" : address;
}

}  // namespace

int run_view(int argc, char** argv) {
  view::ViewOptions o;
  if (const auto code = view::parse_view_options(argc, argv, o, std::cout, std::cerr)) return *code;

  std::vector<config::Room> rooms;
  std::vector<std::string> room_ids;
  for (const auto& f : o.room_files) {
    auto room = config::load_room(f);
    if (!room.ok()) {
      std::fprintf(stderr, "pomnet view: %s\n", room.error().c_str());
      return 2;
    }
    room_ids.push_back(room->id());
    rooms.push_back(std::move(*room));
  }
  std::vector<std::string> looked_in;
  const auto web_dir = view::find_web_dir(o.web_dir, &looked_in);
  if (!web_dir) {
    std::string where;
    for (const auto& l : looked_in) where += (where.empty() ? "" : ", ") + l;
    std::fprintf(stderr,
                 "pomnet view: the page's files (index.html) are not in %s; give --web DIR\n",
                 where.c_str());
    return 1;
  }
  auto files = view::WebFiles::load(*web_dir);
  if (!files.ok()) {
    std::fprintf(stderr, "pomnet view: %s\n", files.error().c_str());
    return 1;
  }

  auto& stop = dds::ShutdownSignal::install();
  dds::StatusRegistry registry("starting");
  try {
    view::BridgeOptions bo;
    bo.image_rate_hz = o.image_rate_hz;
    bo.queue.max_entries = o.client_queue;
    bo.queue.max_bytes = o.client_queue_bytes;
    bo.queue.per_subscription = std::min<std::size_t>(16, o.client_queue);
    view::Bridge bridge(rooms, bo, registry);
    files->add("rooms.json", "application/json", view::rooms_json(rooms));

    view::WsServerOptions so;
    so.address = o.listen_address;
    so.port = o.listen_port;
    view::WsServer::Handlers h;
    h.open = [&bridge](std::function<void()> wake) { return bridge.open_session(std::move(wake)); };
    h.greeting = [&bridge](view::WsServer::SessionId id) { return bridge.greeting(id); };
    h.text = [&bridge](view::WsServer::SessionId id, const std::string& t) {
      return bridge.handle_text(id, t);
    };
    h.next_frame = [&bridge](view::WsServer::SessionId id, std::string& f) {
      return bridge.next_frame(id, f);
    };
    h.close = [&bridge](view::WsServer::SessionId id) { bridge.close_session(id); };
    h.http = [&files](const std::string& method, const std::string& resource) {
      return files->answer(method, resource);
    };
    view::WsServer server(so, std::move(h));
    server.start();

    if (o.dds.name.empty()) o.dds.name = "pomnet-view";
    dds::Participant participant(o.dds);
    dds::StatusReporterOptions ro;
    ro.node = "view/" + host_name() + "/" + std::to_string(server.port());
    ro.kind = "view";
    ro.rate_counter = "sent";
    dds::StatusReporter reporter(participant, registry, ro);
    {
      std::vector<std::unique_ptr<dds::ReaderBase>> readers;
      auto on = [&bridge](const auto& sample) { bridge.on_sample(sample); };
      readers.push_back(record::subscribe_topic<pomnet::Silhouette>(participant, room_ids, on));
      readers.push_back(record::subscribe_topic<pomnet::UwbReading>(participant, room_ids, on));
      readers.push_back(record::subscribe_topic<pomnet::OccupancyMap>(participant, room_ids, on));
      readers.push_back(record::subscribe_topic<pomnet::Detections>(participant, room_ids, on));
      readers.push_back(record::subscribe_topic<pomnet::Tracks>(participant, room_ids, on));
      readers.push_back(record::subscribe_topic<pomnet::NodeStatus>(participant, room_ids, on));
      registry.set_state("running");
      reporter.start();
      std::string ids;
      for (const auto& r : room_ids) ids += (ids.empty() ? "" : ",") + r;
      const std::string host = url_host(o.listen_address) + ":" + std::to_string(server.port());
      std::fprintf(stderr,
                   "pomnet view: http://%s/ (page) and ws://%s/ (Foxglove, foxglove.websocket.v1); "
                   "rooms %s, "
                   "domain %d, %zu channels\n",
                   host.c_str(), host.c_str(), ids.c_str(), participant.domain_id(),
                   bridge.channels().size());
      const auto t0 = std::chrono::steady_clock::now();
      auto last_print = t0;
      while (!stop.wait_for(std::chrono::milliseconds(500))) {
        bridge.publish_camera_states();
        const auto now = std::chrono::steady_clock::now();
        if (o.duration_s > 0 && now - t0 >= std::chrono::duration<double>(o.duration_s)) break;
        if (!o.quiet && now - last_print >= std::chrono::seconds(5)) {
          last_print = now;
          std::fprintf(
              stderr, "pomnet view: %zu client(s), received %llu, sent %llu, dropped %llu\n",
              server.connections(),
              static_cast<unsigned long long>(registry.counter_value("received")),
              static_cast<unsigned long long>(registry.counter_value("sent")),
              static_cast<unsigned long long>(registry.counter_value("dropped_client_queue_full")));
        }
      }
      readers.clear();  // no more samples into the bridge
    }
    registry.set_state("stopped");
    reporter.stop();
    server.stop();
    std::fprintf(
        stderr,
        "pomnet view: stopped; received %llu, sent %llu, dropped (client queues full) %llu\n",
        static_cast<unsigned long long>(registry.counter_value("received")),
        static_cast<unsigned long long>(registry.counter_value("sent")),
        static_cast<unsigned long long>(registry.counter_value("dropped_client_queue_full")));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pomnet view: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace pomnet::tools
