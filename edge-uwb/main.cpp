// pomnet-edge-uwb: the UWB gateway (--help). Parses the arguments, loads the
// room, publishes until SIGINT/SIGTERM (or the CSV log's end).
#include <cstdio>

#include "pomnet/edge_uwb/app.hpp"

int main(int argc, char** argv) {
  using namespace pomnet::edge_uwb;
  AppOptions options;
  if (const auto code = parse_args(argc, argv, options)) return *code;
  UwbApp app(std::move(options));
  int code = app.configure();
  if (code == pomnet::kExitOk) code = app.run(&pomnet::dds::ShutdownSignal::install());
  if (code != pomnet::kExitOk) std::fprintf(stderr, "pomnet-edge-uwb: %s\n", app.error().c_str());
  return code;
}
