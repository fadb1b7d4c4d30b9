// pomnet-edge-camera: one camera's frames to silhouettes on DDS (--help).
#include <cstdio>

#include "pomnet/edge_camera/app.hpp"
#include "pomnet/edge_camera/options.hpp"

int main(int argc, char** argv) {
  using namespace pomnet::edge_camera;
  auto options = parse_args(argc, argv);
  if (!options) {
    std::fprintf(stderr, "pomnet-edge-camera: %s\n", options.error().c_str());
    return pomnet::kExitUsage;
  }
  if (options->help) {
    std::fputs(options->help_output.c_str(), stdout);
    return pomnet::kExitOk;
  }
  return run_app(*options);
}
