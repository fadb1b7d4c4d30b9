// pomnet-edge-uwb: the UWB gateway. Parses the arguments, loads the room,
// builds the gateway, publishes until SIGINT/SIGTERM (or the CSV log's end).
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include <spdlog/spdlog.h>

#include "pomnet/config/room.hpp"
#include "pomnet/dds/logging.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/shutdown.hpp"
#include "pomnet/dds/status_reporter.hpp"
#include "pomnet/edge_uwb/dds_sink.hpp"
#include "pomnet/edge_uwb/gateway.hpp"

namespace {

constexpr int kExitOk = 0, kExitRuntime = 1, kExitUsage = 2, kExitSetup = 3;

constexpr const char* kHelp =
    "usage: pomnet-edge-uwb --room FILE --input URI [options]\n"
    "\n"
    "Reads UWB tag positions from an RTLS, transforms them into the room frame,\n"
    "validates them and publishes UwbReading on pomnet/uwb (partition\n"
    "pomnet.room.<id>), with a NodeStatus on pomnet/status every second.\n"
    "\n"
    "required:\n"
    "  --room FILE           room description (protobuf text): id, grid, uwb transform, tags\n"
    "  --input URI           udp://ADDR:PORT   40-byte DIMENSION4-style packets (bind address, port)\n"
    "                        tcp://HOST:PORT   text lines tag,time,x,y,z,f6 (client, reconnects)\n"
    "                        csv:FILE          CSV log tag,time_ns,x,y,z,sigma (the simulator's)\n"
    "options:\n"
    "  --realtime            CSV: replay with the log's original timing (default)\n"
    "  --fast                CSV: replay as fast as possible\n"
    "  --byte-order B        UDP: network (default) or little\n"
    "  --epoch-offset-ns N   added to the input's times to make UTC ns (default 0: UTC already)\n"
    "  --sixth-field F       TCP lines: variance (default, m^2), sigma (m) or quality (0..1)\n"
    "  --default-sigma M     sigma when the input gives none, metres (default 0.15)\n"
    "  --max-skew S          drop readings farther than S seconds from the host clock\n"
    "                        (default 2 for udp/tcp, 0 = off, the default for csv)\n"
    "  --drop-unknown-tags   drop tags that the room description does not list\n"
    "  --reconnect-min MS    TCP: first reconnect delay (default 100)\n"
    "  --reconnect-max MS    TCP: longest reconnect delay (default 5000)\n"
    "  --node NAME           node name in NodeStatus (default edge-uwb/<room>/<host>-<pid>)\n"
    "  --log-level L         trace, debug, info, warn, error, off (default info)\n"
    "%s"
    "  -h, --help            this text\n"
    "\n"
    "exit status: 0 stopped by SIGINT/SIGTERM or the CSV log ended; 1 the input\n"
    "failed while running; 2 bad arguments; 3 setup failed (room file, DDS, socket).\n";

struct Args {
  std::string room_file, input, node;
  bool realtime = true;
  pomnet::dds::ParticipantOptions dds;
  pomnet::edge_uwb::GatewayOptions gateway;
  pomnet::edge_uwb::ValidatorOptions validator;
  bool skew_given = false;
  spdlog::level::level_enum level = spdlog::level::info;
};

double parse_number(std::string_view opt, const char* s, double lo, double hi) {
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (*s == '\0' || *end != '\0' || !(v >= lo && v <= hi)) {
    throw std::invalid_argument(std::string(opt) + ": '" + s + "' is not a number in [" +
                                std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return v;
}

// Returns true when --help was asked for.
bool parse_args(int argc, char** argv, Args& a) {
  using namespace pomnet::edge_uwb;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "-h" || arg == "--help") return true;
    if (const int n = pomnet::dds::parse_participant_option(argc, argv, i, a.dds); n > 0) {
      i += n - 1;
      continue;
    }
    if (arg == "--realtime") { a.realtime = true; continue; }
    if (arg == "--fast") { a.realtime = false; continue; }
    if (arg == "--drop-unknown-tags") { a.validator.drop_unknown_tags = true; continue; }
    if (i + 1 >= argc) throw std::invalid_argument("unknown option or missing value: '" + std::string(arg) + "'");
    const char* v = argv[++i];
    const std::string_view value = v;
    if (arg == "--room") {
      a.room_file = value;
    } else if (arg == "--input") {
      a.input = value;
    } else if (arg == "--byte-order") {
      if (value == "network") a.gateway.packet.byte_order = ByteOrder::kNetwork;
      else if (value == "little") a.gateway.packet.byte_order = ByteOrder::kLittleEndian;
      else throw std::invalid_argument("--byte-order: want network or little, got '" + std::string(value) + "'");
    } else if (arg == "--epoch-offset-ns") {
      char* end = nullptr;
      const long long n = std::strtoll(v, &end, 10);
      if (*v == '\0' || *end != '\0') throw std::invalid_argument("--epoch-offset-ns: '" + std::string(value) + "' is not an integer");
      a.gateway.packet.epoch_offset_ns = n;
      a.gateway.line.epoch_offset_ns = n;
      a.gateway.csv.epoch_offset_ns = n;
    } else if (arg == "--sixth-field") {
      if (value == "variance") a.gateway.line.sixth = SixthField::kVariance;
      else if (value == "sigma") a.gateway.line.sixth = SixthField::kSigma;
      else if (value == "quality") a.gateway.line.sixth = SixthField::kQuality;
      else throw std::invalid_argument("--sixth-field: want variance, sigma or quality, got '" + std::string(value) + "'");
    } else if (arg == "--default-sigma") {
      a.validator.default_sigma = parse_number(arg, v, 0.0, 100.0);
    } else if (arg == "--max-skew") {
      a.validator.max_skew_ns = pomnet::seconds_to_ns(parse_number(arg, v, 0.0, 1e6));
      a.skew_given = true;
    } else if (arg == "--reconnect-min") {
      a.gateway.reconnect_min_ms = static_cast<int>(parse_number(arg, v, 1, 600'000));
    } else if (arg == "--reconnect-max") {
      a.gateway.reconnect_max_ms = static_cast<int>(parse_number(arg, v, 1, 600'000));
    } else if (arg == "--node") {
      a.node = value;
    } else if (arg == "--log-level") {
      const auto l = pomnet::dds::parse_log_level(value);
      if (!l) throw std::invalid_argument("--log-level: unknown level '" + std::string(value) + "'");
      a.level = *l;
    } else {
      throw std::invalid_argument("unknown option '" + std::string(arg) + "'");
    }
  }
  if (a.room_file.empty()) throw std::invalid_argument("--room FILE is required");
  if (a.input.empty()) throw std::invalid_argument("--input URI is required");
  if (a.gateway.reconnect_max_ms < a.gateway.reconnect_min_ms) {
    throw std::invalid_argument("--reconnect-max must be >= --reconnect-min");
  }
  return false;
}

}  // namespace

namespace pomnet::edge_uwb {

int run_main(int argc, char** argv) {
  Args a;
  try {
    if (parse_args(argc, argv, a)) {
      std::printf(kHelp, dds::kParticipantOptionsHelp);
      return kExitOk;
    }
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "pomnet-edge-uwb: %s (see --help)\n", e.what());
    return kExitUsage;
  }
  dds::init_logging("edge-uwb", a.level);
  auto& stop = dds::ShutdownSignal::install();

  auto input = parse_input(a.input);
  if (!input) {
    spdlog::error("{}", input.error());
    return kExitUsage;
  }
  a.gateway.input = *input;
  a.gateway.realtime = a.realtime;
  if (input->kind == InputSpec::Kind::kCsv && !a.skew_given) a.validator.max_skew_ns = 0;

  auto room = config::load_room(a.room_file);
  if (!room) {
    spdlog::error("{}", room.error());
    return kExitSetup;
  }
  auto frame = RoomFrame::from_room(*room);
  if (!frame) {
    spdlog::error("{}: {}", a.room_file, frame.error());
    return kExitSetup;
  }
  const std::string room_id = room->id();
  if (a.node.empty()) {
    char host[128] = {};
    ::gethostname(host, sizeof(host) - 1);
    a.node = "edge-uwb/" + room_id + "/" + host + "-" + std::to_string(::getpid());
  }

  try {
    dds::StatusRegistry registry("starting");
    dds::Participant participant(a.dds);
    DdsSink sink(participant, room_id);
    dds::StatusReporter reporter(participant, registry,
                                 {.node = a.node, .kind = "edge-uwb", .room = room_id,
                                  .period = std::chrono::milliseconds(1000), .rate_counter = "published",
                                  .partitions = {}});
    Validator validator(std::move(*frame), a.validator, registry);
    Gateway gateway(a.gateway, validator, sink, registry);
    if (Status s = gateway.open(); !s) {
      spdlog::error("{}", s.message);
      return kExitSetup;
    }
    if (input->kind == InputSpec::Kind::kUdp) {
      spdlog::info("listening on udp://{}:{} for room {}", input->host, gateway.udp_port(), room_id);
    } else {
      spdlog::info("reading {} for room {}", a.input, room_id);
    }
    reporter.start();
    const Status s = gateway.run(stop.fd());
    reporter.stop();
    spdlog::info("stopping: {} readings in, {} published, {} dropped", registry.counter_value("readings_in"),
                 registry.counter_value("published"), registry.counter_value("dropped_total"));
    if (!s) {
      spdlog::error("{}", s.message);
      return kExitRuntime;
    }
  } catch (const std::exception& e) {
    spdlog::error("setup failed: {}", e.what());
    return kExitSetup;
  }
  return kExitOk;
}

}  // namespace pomnet::edge_uwb

int main(int argc, char** argv) { return pomnet::edge_uwb::run_main(argc, argv); }
