#pragma once
// The command line of pomnet-edge-camera, parsed into one struct (pure: no
// DDS; the main turns the DDS fields into dds::ParticipantOptions), on the
// common options layer: the option table is the --help text (help_text()),
// which documents every option, its default and the exit codes.

#include <cstdint>
#include <optional>
#include <string>

#include "pomnet/clock.hpp"
#include "pomnet/exit_codes.hpp"
#include "pomnet/edge_camera/pipeline.hpp"
#include "pomnet/edge_camera/source.hpp"
#include "pomnet/status.hpp"

namespace pomnet::edge_camera {

// Exit codes: pomnet/exit_codes.hpp (kExitOk: source ended, --once done, or
// SIGINT/SIGTERM; kExitRuntime: DDS, debug output; kExitUsage; kExitConfig:
// room file unreadable or invalid, camera not in it; kExitSource: the source
// cannot be opened).

struct AppOptions {
  bool help = false;                 // --help or --version: print help_output, exit 0
  std::string help_output;
  std::string room_file;
  std::string camera_id;
  std::string source;                // the --source argument as given
  SourceSpec source_spec;            // parsed from it
  // DDS
  std::string profile_file;
  std::string profile_name;
  int domain_id = 0;
  std::string node_name;             // empty: "edge-camera/<room>/<camera>"
  // Source
  std::optional<TimeNs> start_time_ns;  // files: capture time of frame 0; default: now
  double fps = 0;                    // files: override the file's rate; 0 = file's, else the room's
  double rate = 1.0;                 // files: pacing factor, 0 = as fast as possible
  double reconnect_max_s = 8.0;      // live: longest back-off between re-opens
  // Pipeline
  PipelineOptions pipeline;
  // Debugging
  std::uint64_t once = 0;            // frames to process, 0 = until the source ends
  std::string write_masks;           // folder, empty = none
  std::string write_overlay;         // folder, empty = none
  bool no_publish = false;           // no DDS at all (debug files only)
  std::string log_level = "info";
};

// argv[0] is the program name. A bad option or value gives one line naming
// it; --help sets help and skips the checks of required options.
Result<AppOptions> parse_args(int argc, const char* const* argv);

// What --help prints.
std::string help_text();

// "now", an integer (UTC ns), or seconds with a fraction ("1700000000.5").
Result<TimeNs> parse_start_time(std::string_view text);

}  // namespace pomnet::edge_camera
