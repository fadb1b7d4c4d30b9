#pragma once
// A child process: started with posix_spawn, stdout and stderr to a log
// file, stopped with SIGTERM (SIGKILL if it does not go within the grace
// period). Never left behind: the destructor kills it. Used by the demo to
// run the pomnet processes and by integration tests to run the real ones.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace pomnet {

class ChildProcess {
 public:
  // argv[0] is the executable's path. started() tells whether it began.
  ChildProcess(std::vector<std::string> argv, std::string log_path) : log_path_(std::move(log_path)) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    std::vector<char*> args;
    for (auto& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    if (posix_spawn(&pid_, args[0], &actions, nullptr, args.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~ChildProcess() {
    if (running()) {
      ::kill(pid_, SIGKILL);
      wait_for_exit(std::chrono::seconds(5));
    }
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool started() const { return pid_ > 0; }
  bool running() { return started() && !exit_code_ && !reap(false); }
  pid_t pid() const { return pid_; }

  void signal(int sig) {
    if (running()) ::kill(pid_, sig);
  }

  // Exit code (128 + signal when killed by one), or nullopt on timeout.
  std::optional<int> wait_for_exit(std::chrono::milliseconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (!exit_code_) {
      if (reap(false)) break;
      if (std::chrono::steady_clock::now() >= until) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return exit_code_;
  }

  // SIGTERM, then the exit code; SIGKILL after `grace`.
  std::optional<int> stop(std::chrono::milliseconds grace = std::chrono::seconds(5)) {
    signal(SIGTERM);
    auto code = wait_for_exit(grace);
    if (!code) {
      signal(SIGKILL);
      wait_for_exit(std::chrono::seconds(5));
    }
    return code;
  }

  std::string log() const {
    std::ifstream in(log_path_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  bool reap(bool block) {
    if (exit_code_) return true;
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, block ? 0 : WNOHANG);
    if (r != pid_) return false;
    exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return true;
  }

  std::string log_path_;
  pid_t pid_ = -1;
  std::optional<int> exit_code_;
};

}  // namespace pomnet
