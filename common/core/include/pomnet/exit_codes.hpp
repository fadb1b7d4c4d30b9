#pragma once
// The exit codes of every pomnet process and subcommand (pomnet-edge-camera,
// pomnet-edge-uwb, pomnet-fusion-server, pomnet <command>, the benches).
// pomnet::options::setup() prints kExitCodesHelp as the footer of --help.

namespace pomnet {

inline constexpr int kExitOk = 0;       // done: finished, stopped by SIGINT/SIGTERM, --help, --version
inline constexpr int kExitRuntime = 1;  // failure while running: DDS, an input or output file, a check that failed
inline constexpr int kExitUsage = 2;    // bad command line: unknown option, bad or missing value
inline constexpr int kExitConfig = 3;   // bad configuration: a room file unreadable or invalid, or
                                        // what the command line names is not in it
inline constexpr int kExitSource = 4;   // a live source or input cannot be opened (camera, stream, RTLS socket)

inline constexpr const char* kExitCodesHelp =
    "Exit codes:\n"
    "  0  done: finished, stopped by SIGINT/SIGTERM, --help or --version\n"
    "  1  failure while running (DDS, an input or output file, a failed check)\n"
    "  2  bad command line (one line on stderr names the option)\n"
    "  3  bad configuration: a room file unreadable or invalid, or what the\n"
    "     command line names (camera, room id) is not in it\n"
    "  4  a live source or input cannot be opened (camera, stream, RTLS socket)\n"
    "Errors are one line on stderr.";

}  // namespace pomnet
