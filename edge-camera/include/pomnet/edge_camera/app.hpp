#pragma once
// The whole edge-camera process behind pomnet-edge-camera's main: load the
// room, build the pipeline, open the source, create the participant, run the
// frame loop on a worker thread while this thread publishes status and waits
// for SIGINT/SIGTERM. Returns an exit code of options.hpp; every failure has
// been reported as one line on stderr.

#include "pomnet/edge_camera/options.hpp"

namespace pomnet::edge_camera {

int run_app(const AppOptions& options);

}  // namespace pomnet::edge_camera
