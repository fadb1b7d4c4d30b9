#pragma once
// The DDS participant settings and the command-line options that fill them,
// shared by every process and DDS subcommand. Header only, with no Fast DDS
// in it (target pomnet::dds_options), so that pure option parsers (the edge
// camera's) can add them too:
//   --profile FILE        Fast DDS XML profile file
//   --profile-name NAME   participant profile in FILE
//   --domain N            DDS domain id, 0..232

#include <string>

#include "pomnet/options/options.hpp"

namespace pomnet::dds {

struct ParticipantOptions {
  int domain_id = 0;
  std::string profile_file;  // XML; empty: environment or built-in defaults
  std::string profile_name;  // participant profile in profile_file; empty: its default
  std::string name;          // participant name; empty: the profile's, else "pomnet"
};

// Adds the three options to app, in a "DDS" group, filling the fields given.
inline void add_participant_options(CLI::App& app, std::string& profile_file, std::string& profile_name,
                                    int& domain_id) {
  app.add_option("--profile", profile_file,
                 "Fast DDS XML profile file (default: $FASTRTPS_DEFAULT_PROFILES_FILE,\n"
                 "else Fast DDS defaults: UDPv4 + shared memory, multicast discovery)")
      ->option_text("FILE")
      ->group("DDS");
  app.add_option("--profile-name", profile_name, "participant profile in FILE (default: the file's default profile)")
      ->option_text("NAME")
      ->group("DDS");
  app.add_option("--domain", domain_id, "DDS domain id, 0..232")
      ->option_text("N")
      ->check(options::whole(0, 232))
      ->group("DDS");
}

inline void add_participant_options(CLI::App& app, ParticipantOptions& options) {
  add_participant_options(app, options.profile_file, options.profile_name, options.domain_id);
}

}  // namespace pomnet::dds
