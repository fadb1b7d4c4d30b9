#pragma once
// The command-line layer of every pomnet executable and subcommand, on CLI11.
// The option table is the help: each option's line comes from its
// description, and its default is appended ("(default 1)") unless the
// description already says what the default is.
//
//   CLI::App app{"Republishes MCAP recordings with their original timing.", "pomnet replay"};
//   options::setup(app, "FILE.mcap... [options]");
//   app.add_option("--rate", o.rate, "speed factor")->check(options::positive());
//   options::add_seconds(app, "--duration", o.duration_s, "stop after this long");
//   dds::add_participant_options(app, o.dds);        // --profile, --profile-name, --domain
//   if (const auto code = options::parse(app, argc, argv)) return *code;
//
// parse() returns nothing to go on, 0 after --help/--version (printed on
// stdout), kExitUsage (2) after a bad command line, with one line on stderr
// that names the option: "pomnet replay: --rate: needs a number > 0, not 'x'".
// Exit codes: pomnet/exit_codes.hpp.

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "pomnet/exit_codes.hpp"
#include "pomnet/status.hpp"

namespace pomnet::options {

// The pomnet conventions on an app: -h/--help, --version, the exit codes as
// the help's footer (after `footer`, when given), defaults captured and shown,
// the usage line "usage: NAME USAGE" when usage is given.
void setup(CLI::App& app, std::string usage = {}, std::string footer = {});

// What parsing a command line came to.
struct Outcome {
  enum class Kind { kGoOn, kHelp, kVersion, kError };
  Kind kind = Kind::kGoOn;
  std::string text;  // the help or version text, or the one-line error
  int exit_code() const { return kind == Kind::kError ? kExitUsage : kExitOk; }
};
// argv[0] is the program (or subcommand) name and is skipped.
Outcome try_parse(CLI::App& app, int argc, const char* const* argv);
// try_parse, printing: help/version on stdout, an error as one line on stderr
// prefixed with the app's name. Nothing: go on; otherwise the exit code.
std::optional<int> parse(CLI::App& app, int argc, const char* const* argv);
// What parse() prints and returns, for an outcome in hand (after checks of
// one's own on a kGoOn): `name` prefixes the error line.
std::optional<int> report(const Outcome& outcome, const std::string& name);

// The app's help text (what --help prints).
std::string help(const CLI::App& app);

// ---- value checks (CLI11 validators; messages name the value and the rule,
// CLI11 prefixes the option's name) ----
CLI::Validator whole(long long low, long long high);  // a whole number in [low, high]
// A finite number in [low, high]; in (low, high] with open_low.
CLI::Validator number(double low, double high, bool open_low = false);
CLI::Validator positive();                            // a finite number > 0
CLI::Validator non_negative();                        // a finite number >= 0
CLI::Validator one_of(std::vector<std::string> choices);
CLI::Validator host_port();      // HOST:PORT, port 1..65535 (HOST a name or an IPv4 address)
CLI::Validator existing_file();  // a readable regular file

// ---- options with their own syntax ----
// Seconds: "1.5", "1.5s", "250ms", "20us", "2m" or "2min", "1h". Checked
// against [low, high] seconds.
CLI::Option* add_seconds(CLI::App& app, const std::string& name, double& seconds, const std::string& help,
                         double low = 0, double high = 1e9);
// The same syntax, as a pure function (nothing on bad text).
Result<double> seconds_from_text(std::string_view text);

// An option whose value `set` parses; `set` throws std::invalid_argument (or
// returns a non-ok Status) with a message that becomes the option's error.
// `default_text` is shown as its default in the help.
CLI::Option* add_parsed(CLI::App& app, const std::string& name, const std::string& metavar,
                        const std::string& help, std::function<Status(const std::string&)> set,
                        const std::string& default_text = {});

// A comma-separated list (and/or the option repeated); empty items dropped.
CLI::Option* add_list(CLI::App& app, const std::string& name, const std::string& metavar,
                      std::vector<std::string>& target, const std::string& help);

// One of a fixed set of words, stored as its value: add_choice(app, "--solver",
// o.kind, {{"fast", Kind::kFast}, {"naive", Kind::kNaive}}, "POM implementation").
template <typename T>
CLI::Option* add_choice(CLI::App& app, const std::string& name, T& target,
                        std::vector<std::pair<std::string, T>> choices, const std::string& help) {
  std::string metavar, current;
  for (const auto& [word, value] : choices) {
    metavar += (metavar.empty() ? "" : "|") + word;
    if (value == target && current.empty()) current = word;
  }
  return add_parsed(
      app, name, metavar, help,
      [&target, choices, metavar](const std::string& v) {
        for (const auto& [word, value] : choices) {
          if (word == v) {
            target = value;
            return Status::ok_status();
          }
        }
        return Status::error("'" + v + "' is not one of " + metavar);
      },
      current);
}

}  // namespace pomnet::options
