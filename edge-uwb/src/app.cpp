#include "pomnet/edge_uwb/app.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <limits>
#include <thread>

#include <spdlog/spdlog.h>

#include "pomnet/config/room.hpp"
#include "pomnet/dds/logging.hpp"
#include "pomnet/dds/log_level_option.hpp"
#include "pomnet/dds/participant_options.hpp"
#include "pomnet/dds/status_reporter.hpp"
#include "pomnet/edge_uwb/dds_sink.hpp"

namespace pomnet::edge_uwb {

namespace {

constexpr const char* kName = "pomnet-edge-uwb";

constexpr const char* kDescription = R"(Reads UWB tag positions from an RTLS, transforms them into the room frame,
validates them and publishes UwbReading on pomnet/uwb (partition
pomnet.room.<id>), with a NodeStatus on pomnet/status every second.)";

}  // namespace

void add_options(CLI::App& app, AppOptions& o) {
  options::setup(app, "--room FILE --input URI [options]");
  app.description(kDescription);
  const std::string required = "Required";
  app.add_option("--room", o.room_file, "room description (protobuf text): id, grid, uwb transform, tags")
      ->option_text("FILE")
      ->group(required);
  options::add_parsed(app, "--input", "URI",
                      "udp://ADDR:PORT   40-byte DIMENSION4-style packets (bind address, port)\n"
                      "tcp://HOST:PORT   text lines tag,time,x,y,z,f6 (client, reconnects)\n"
                      "csv:FILE          CSV log tag,time_ns,x,y,z,sigma (the simulator's)",
                      [&o](const std::string& v) {
                        auto input = parse_input(v);
                        if (!input) return Status::error(input.error());
                        o.input = v;
                        o.gateway.input = *input;
                        return Status::ok_status();
                      })
      ->group(required);

  const std::string input = "Input";
  app.add_flag_callback("--realtime", [&o] { o.gateway.realtime = true; },
                        "CSV: replay with the log's original timing (default)")
      ->group(input);
  app.add_flag_callback("--fast", [&o] { o.gateway.realtime = false; }, "CSV: replay as fast as possible")
      ->group(input);
  options::add_choice(app, "--byte-order", o.gateway.packet.byte_order,
                      {{"network", ByteOrder::kNetwork}, {"little", ByteOrder::kLittleEndian}},
                      "UDP: byte order of the packets")
      ->group(input);
  options::add_parsed(
      app, "--epoch-offset-ns", "N", "added to the input's times to make UTC ns (default 0: UTC already)",
      [&o](const std::string& v) {
        std::string s = v;
        const auto e = options::whole(std::numeric_limits<long long>::min(), std::numeric_limits<long long>::max())(s);
        if (!e.empty()) return Status::error(e);
        const long long n = std::stoll(v);
        o.gateway.packet.epoch_offset_ns = n;
        o.gateway.line.epoch_offset_ns = n;
        o.gateway.csv.epoch_offset_ns = n;
        return Status::ok_status();
      })
      ->group(input);
  options::add_choice(app, "--sixth-field", o.gateway.line.sixth,
                      {{"variance", SixthField::kVariance}, {"sigma", SixthField::kSigma},
                       {"quality", SixthField::kQuality}},
                      "TCP lines: variance (m^2), sigma (m) or quality (0..1)")
      ->group(input);
  app.add_option("--reconnect-min", o.gateway.reconnect_min_ms, "TCP: first reconnect delay, ms")
      ->option_text("MS")
      ->check(options::whole(1, 600'000))
      ->group(input);
  app.add_option("--reconnect-max", o.gateway.reconnect_max_ms, "TCP: longest reconnect delay, ms")
      ->option_text("MS")
      ->check(options::whole(1, 600'000))
      ->group(input);

  const std::string validation = "Validation";
  app.add_option("--default-sigma", o.validator.default_sigma, "sigma when the input gives none, metres")
      ->option_text("M")
      ->check(options::number(0, 100))
      ->group(validation);
  options::add_parsed(app, "--max-skew", "S",
                      "drop readings farther than S seconds from the host clock\n"
                      "(default 2 for udp/tcp, 0 = off, the default for csv)",
                      [&o](const std::string& v) {
                        auto s = options::seconds_from_text(v);
                        if (!s || *s < 0 || *s > 1e6)
                          return Status::error("needs seconds from 0 to 1e+06, not '" + v + "'");
                        o.validator.max_skew_ns = seconds_to_ns(*s);
                        o.skew_given = true;
                        return Status::ok_status();
                      })
      ->group(validation);
  app.add_flag("--drop-unknown-tags", o.validator.drop_unknown_tags,
               "drop tags that the room description does not list")
      ->group(validation);

  app.add_option("--node", o.node, "node name in NodeStatus (default edge-uwb/<room>/<host>-<pid>)")
      ->option_text("NAME");
  dds::add_log_level_option(app, o.log_level);
  dds::add_participant_options(app, o.dds);
}

options::Outcome try_parse_args(int argc, const char* const* argv, AppOptions& o) {
  CLI::App app{"", kName};
  add_options(app, o);
  auto outcome = options::try_parse(app, argc, argv);
  if (outcome.kind != options::Outcome::Kind::kGoOn) return outcome;
  // Required, checked after parsing so that an unknown option is named first.
  const char* error = o.room_file.empty()                                        ? "--room FILE is required"
                      : o.input.empty()                                          ? "--input URI is required"
                      : o.gateway.reconnect_max_ms < o.gateway.reconnect_min_ms ? "--reconnect-max must be >= --reconnect-min"
                                                                                 : nullptr;
  if (error != nullptr) return {options::Outcome::Kind::kError, error};
  return outcome;
}

std::optional<int> parse_args(int argc, const char* const* argv, AppOptions& o) {
  return options::report(try_parse_args(argc, argv, o), kName);
}

std::string help_text() {
  AppOptions o;
  CLI::App app{"", kName};
  add_options(app, o);
  return options::help(app);
}

UwbApp::UwbApp(AppOptions options) : options_(std::move(options)) {
  if (::pipe2(stop_pipe_, O_CLOEXEC | O_NONBLOCK) != 0) stop_pipe_[0] = stop_pipe_[1] = -1;
}

UwbApp::~UwbApp() {
  for (int fd : stop_pipe_)
    if (fd >= 0) ::close(fd);
}

int UwbApp::fail(int code, std::string message) {
  error_ = std::move(message);
  return code;
}

int UwbApp::configure() {
  auto room = config::load_room(options_.room_file);
  if (!room) return fail(kExitConfig, room.error());
  auto frame = RoomFrame::from_room(*room);
  if (!frame) return fail(kExitConfig, options_.room_file + ": " + frame.error());
  if (options_.gateway.input.kind == InputSpec::Kind::kCsv && !options_.skew_given)
    options_.validator.max_skew_ns = 0;
  if (options_.node.empty()) {
    char host[128] = {};
    ::gethostname(host, sizeof(host) - 1);
    options_.node = "edge-uwb/" + room->id() + "/" + host + "-" + std::to_string(::getpid());
  }
  room_ = std::move(room).value();
  frame_ = std::move(frame).value();
  return kExitOk;
}

void UwbApp::stop() {
  if (stop_pipe_[1] >= 0) {
    const char byte = 1;
    [[maybe_unused]] const auto n = ::write(stop_pipe_[1], &byte, 1);
  }
}

int UwbApp::run(dds::ShutdownSignal* signal) {
  if (!room_ || !frame_) return fail(kExitUsage, "run() before a successful configure()");
  dds::init_logging("edge-uwb", options_.log_level);
  // A signal stops it like stop() does.
  std::jthread forward;
  if (signal != nullptr) {
    forward = std::jthread([this, signal](std::stop_token st) {
      while (!st.stop_requested()) {
        if (signal->wait_for(std::chrono::milliseconds(100))) {
          stop();
          return;
        }
      }
    });
  }
  const std::string room_id = room_->id();
  const InputSpec& input = options_.gateway.input;
  try {
    dds::StatusRegistry registry("starting");
    dds::Participant participant(options_.dds);
    DdsSink sink(participant, room_id);
    dds::StatusReporter reporter(participant, registry,
                                 {.node = options_.node, .kind = "edge-uwb", .room = room_id,
                                  .period = std::chrono::milliseconds(1000), .rate_counter = "published",
                                  .partitions = {}});
    Validator validator(*frame_, options_.validator, registry);
    Gateway gateway(options_.gateway, validator, sink, registry);
    if (Status s = gateway.open(); !s) return fail(kExitSource, s.message);
    if (input.kind == InputSpec::Kind::kUdp) {
      spdlog::info("listening on udp://{}:{} for room {}", input.host, gateway.udp_port(), room_id);
    } else {
      spdlog::info("reading {} for room {}", options_.input, room_id);
    }
    reporter.start();
    const Status s = gateway.run(stop_pipe_[0]);
    reporter.stop();
    spdlog::info("stopping: {} readings in, {} published, {} dropped", registry.counter_value("readings_in"),
                 registry.counter_value("published"), registry.counter_value("dropped_total"));
    if (!s) return fail(kExitRuntime, s.message);
  } catch (const std::exception& e) {
    return fail(kExitRuntime, std::string("setup failed: ") + e.what());
  }
  return kExitOk;
}

}  // namespace pomnet::edge_uwb
