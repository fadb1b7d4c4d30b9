#pragma once
// The command line of pomnet-fusion-server, parsed into one struct. The
// option table (add_options) is also the --help text.

#include <optional>
#include <string>
#include <vector>

#include <spdlog/common.h>

#include "pomnet/dds/participant.hpp"
#include "pomnet/fusion/server.hpp"
#include "pomnet/options/options.hpp"

namespace pomnet::fusion {

struct AppOptions {
  std::vector<std::string> rooms;          // room files
  dds::ParticipantOptions participant;     // name empty: the node prefix
  ServerOptions server;
  double duration_s = 0;                   // stop by itself after this long; 0: until stop()/a signal
  spdlog::level::level_enum log_level = spdlog::level::info;
  // Offline mode: files instead of DDS.
  bool offline = false;
  std::string sim_dir, masks, frame_times, uwb, estimates, tracks, mcap;
  bool image_masks_undistorted = false;
};

// Adds every option of pomnet-fusion-server to app, filling o.
void add_options(CLI::App& app, AppOptions& o);

// argv[0] is the program name. Nothing: go on; otherwise the exit code, the
// help or the one-line error already printed (options::parse).
std::optional<int> parse_args(int argc, const char* const* argv, AppOptions& o);
// The same, printing nothing (for tests).
options::Outcome try_parse_args(int argc, const char* const* argv, AppOptions& o);

// What --help prints.
std::string help_text();

}  // namespace pomnet::fusion
