#pragma once
// The pomnet-edge-uwb process behind its main, testable in one process:
// parse_args() fills AppOptions from the option table (also the --help
// text); UwbApp::configure() loads the room and its frame transform;
// run() makes the participant, opens the input and publishes until stop(),
// a signal or the CSV log's end; stop() may come from any thread.
// Exit codes: pomnet/exit_codes.hpp; a failure has its one line in error().

#include <atomic>
#include <optional>
#include <string>

#include <spdlog/common.h>

#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/shutdown.hpp"
#include "pomnet/edge_uwb/core.hpp"
#include "pomnet/edge_uwb/gateway.hpp"
#include "pomnet/options/options.hpp"

namespace pomnet::edge_uwb {

struct AppOptions {
  std::string room_file;
  std::string input;       // the --input URI as given; parsed into gateway.input
  std::string node;        // empty: edge-uwb/<room>/<host>-<pid>
  dds::ParticipantOptions dds;
  GatewayOptions gateway;  // gateway.realtime: --realtime (default) / --fast
  ValidatorOptions validator;
  bool skew_given = false;  // --max-skew given (else csv inputs turn the check off)
  spdlog::level::level_enum log_level = spdlog::level::info;
};

void add_options(CLI::App& app, AppOptions& o);
// Nothing: go on; otherwise the exit code (help or the one-line error printed).
std::optional<int> parse_args(int argc, const char* const* argv, AppOptions& o);
options::Outcome try_parse_args(int argc, const char* const* argv, AppOptions& o);
std::string help_text();

class UwbApp {
 public:
  explicit UwbApp(AppOptions options);
  ~UwbApp();
  UwbApp(const UwbApp&) = delete;
  UwbApp& operator=(const UwbApp&) = delete;

  // kExitOk or kExitConfig (room file unreadable or invalid, no UWB frame).
  int configure();
  // kExitOk: stopped or the CSV log ended; kExitRuntime: DDS setup or the
  // input failed while running; kExitSource: the input cannot be opened.
  int run(dds::ShutdownSignal* signal = nullptr);
  // Thread-safe; run() returns soon after.
  void stop();

  const std::string& error() const { return error_; }

 private:
  int fail(int code, std::string message);

  AppOptions options_;
  std::optional<config::Room> room_;
  std::optional<RoomFrame> frame_;
  std::string error_;
  int stop_pipe_[2] = {-1, -1};  // stop() writes a byte; run() polls it beside the signal
};

}  // namespace pomnet::edge_uwb
