// CLI11's detail::split, inlined at -O2, trips GCC 12's -Wnull-dereference
// (a false positive inside /usr/include/CLI, where the system-header
// exemption no longer applies at that stage): off for this file.
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include "pomnet/view/view_options.hpp"

#include <ostream>

#include "pomnet/dds/participant_options.hpp"
#include "pomnet/options/options.hpp"

namespace pomnet::view {
namespace {

// "ADDR:PORT" (ADDR an IPv4 address or a bracketed IPv6 one, PORT 0..65535).
std::string parse_listen(const std::string& text, ViewOptions& o) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    return "--listen: expected ADDR:PORT, got '" + text + "'";
  std::string addr = text.substr(0, colon);
  if (addr.size() > 2 && addr.front() == '[' && addr.back() == ']')
    addr = addr.substr(1, addr.size() - 2);
  const std::string port = text.substr(colon + 1);
  char* end = nullptr;
  const long p = std::strtol(port.c_str(), &end, 10);
  if (*end != '\0' || p < 0 || p > 65535)
    return "--listen: '" + port + "' is not a port in 0..65535";
  o.listen_address = addr;
  o.listen_port = static_cast<int>(p);
  return {};
}

}  // namespace

std::optional<int> parse_view_options(int argc, char** argv, ViewOptions& o, std::ostream& out,
                                      std::ostream& err) {
  CLI::App app(
      "Shows rooms live: subscribes to their DDS topics and serves them over the Foxglove\n"
      "WebSocket protocol (foxglove.websocket.v1: Foxglove connects to ws://ADDR:PORT) and\n"
      "as a web page at http://ADDR:PORT/ (floor plan, occupancy, people, cameras).\n"
      "Read-only. SIGINT/SIGTERM stops it.",
      "pomnet view");
  options::setup(app, "--room FILE... [options]");
  app.add_option(
         "--room", o.room_files,
         "room description(s); their ids are the rooms shown\n(DDS partitions pomnet.room.<id>)")
      ->required()
      ->check(CLI::ExistingFile)
      ->type_name("FILE...");
  std::string listen = o.listen_address + ":" + std::to_string(o.listen_port);
  app.add_option("--listen", listen,
                 "address and port of the page and the WebSocket (port 0: any free one)")
      ->type_name("ADDR:PORT")
      ->capture_default_str();
  app.add_option("--web", o.web_dir,
                 "the page's files (default: share/pomnet/web next to the\nbinary, else the source "
                 "tree's tools/view/web)")
      ->check(CLI::ExistingDirectory)
      ->type_name("DIR");
  app.add_option("--image-rate", o.image_rate_hz,
                 "silhouette images per camera and second (0: every frame)")
      ->check(CLI::NonNegativeNumber)
      ->type_name("HZ")
      ->capture_default_str();
  app.add_option("--client-queue", o.client_queue,
                 "messages waiting per client; beyond it the oldest go (newest wins),\ncounted as "
                 "dropped_client_queue_full")
      ->check(CLI::PositiveNumber)
      ->type_name("N")
      ->capture_default_str();
  double queue_mb = static_cast<double>(o.client_queue_bytes) / (1 << 20);
  app.add_option("--client-queue-mb", queue_mb, "bytes waiting per client, in MB")
      ->check(CLI::PositiveNumber)
      ->type_name("MB")
      ->capture_default_str();
  app.add_option("--duration", o.duration_s, "stop after S seconds (default: until SIGINT/SIGTERM)")
      ->check(CLI::NonNegativeNumber)
      ->type_name("S");
  app.add_flag("--quiet", o.quiet, "no progress line");
  dds::add_participant_options(app, o.dds);
  const options::Outcome outcome = options::try_parse(app, argc, argv);
  if (outcome.kind == options::Outcome::Kind::kError) {
    err << "pomnet view: " << outcome.text << " (see --help)\n";
    return outcome.exit_code();
  }
  if (outcome.kind != options::Outcome::Kind::kGoOn) {
    out << outcome.text;
    return outcome.exit_code();
  }
  if (const std::string e = parse_listen(listen, o); !e.empty()) {
    err << "pomnet view: " << e << "\n";
    return kExitUsage;
  }
  o.client_queue_bytes = static_cast<std::size_t>(queue_mb * (1 << 20));
  return std::nullopt;
}

}  // namespace pomnet::view
