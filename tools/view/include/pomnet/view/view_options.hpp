#pragma once
// The options of `pomnet view` (CLI11), as one struct with its defaults.

#include <cstddef>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "pomnet/dds/participant.hpp"

namespace pomnet::view {

struct ViewOptions {
  std::vector<std::string>
      room_files;  // --room FILE... (one or more; their ids give the DDS partitions)
  std::string listen_address = "127.0.0.1";
  int listen_port = 8765;          // 0: any free port (printed)
  std::string web_dir;             // --web DIR; empty: next to the binary or the source tree
  double image_rate_hz = 5;        // silhouette images per camera and second; 0: all
  std::size_t client_queue = 256;  // messages waiting per client
  std::size_t client_queue_bytes = 16u << 20;
  double duration_s = 0;  // 0: until SIGINT/SIGTERM
  bool quiet = false;
  dds::ParticipantOptions dds;
};

// Parses argv (argv[0] = "view"). nullopt: go on; a value: exit with it now
// (0 after --help, 2 after an error; the message went to out or err).
std::optional<int> parse_view_options(int argc, char** argv, ViewOptions& options,
                                      std::ostream& out, std::ostream& err);

}  // namespace pomnet::view
