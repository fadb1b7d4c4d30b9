// pomnet-fusion-server: aligns cameras and UWB by capture time, solves POM
// with the UWB term and publishes occupancy maps and detections, for one or
// more rooms; or, with --offline, does the same on files without DDS (--help).
#include <cstdio>

#include "pomnet/fusion/app.hpp"

int main(int argc, char** argv) {
  using namespace pomnet::fusion;
  AppOptions options;
  if (const auto code = parse_args(argc, argv, options)) return *code;
  FusionApp app(std::move(options));
  int code = app.configure();
  if (code == pomnet::kExitOk) code = app.run(app.options().offline ? nullptr : &pomnet::dds::ShutdownSignal::install());
  if (code != pomnet::kExitOk) std::fprintf(stderr, "pomnet-fusion-server: %s\n", app.error().c_str());
  return code;
}
