#pragma once
// One command-line parser for pomnet record and pomnet replay (and any tool
// that wants it): a table of options, each with its help line, so that the
// --help text lists exactly the options that parse.
//
//   OptionParser p("pomnet replay", "FILE.mcap... [options]", "Republishes ...");
//   p.number("--rate", "R", "speed factor (default 1)", options.rate, OptionParser::kPositive);
//   p.flag("--loop", "start again at the end", options.loop);
//   p.positionals("FILE", options.files);
//   p.participant(options.dds);                    // --profile, --domain, ...
//   if (!p.parse(argc, argv)) return 0;             // --help was printed
//
// parse() throws std::invalid_argument with one line naming the option and
// the bad value; callers print it and exit 2.

#include <functional>
#include <string>
#include <vector>

#include "pomnet/dds/participant.hpp"

namespace pomnet::record {

class OptionParser {
 public:
  enum NumberRule { kPositive, kNonNegative };

  OptionParser(std::string command, std::string usage, std::string description);

  // --name VALUE handled by set (which may throw std::invalid_argument).
  OptionParser& value(std::string name, std::string metavar, std::string help,
                      std::function<void(const std::string&)> set);
  OptionParser& flag(std::string name, std::string help, bool& target);
  OptionParser& text(std::string name, std::string metavar, std::string help, std::string& target);
  OptionParser& number(std::string name, std::string metavar, std::string help, double& target,
                       NumberRule rule = kPositive);
  // Comma-separated list, empty items dropped.
  OptionParser& list(std::string name, std::string metavar, std::string help, std::vector<std::string>& target);
  // Arguments that are not options; without this call they are refused.
  OptionParser& positionals(std::string metavar, std::vector<std::string>& target);
  // The DDS participant options (pomnet::dds::parse_participant_option).
  OptionParser& participant(dds::ParticipantOptions& target);

  // False when -h/--help was given (the help is printed on stdout).
  bool parse(int argc, char** argv);
  std::string help() const;

 private:
  struct Option {
    std::string name, metavar, help;
    std::function<void(const std::string&)> set;  // null: a flag
    bool* flag = nullptr;
  };
  std::string command_, usage_, description_;
  std::vector<Option> options_;
  std::string positional_metavar_;
  std::vector<std::string>* positionals_ = nullptr;
  dds::ParticipantOptions* participant_ = nullptr;
};

// "12.5" as a number, or std::invalid_argument naming `option`.
double parse_number(const std::string& option, const std::string& text, OptionParser::NumberRule rule);

}  // namespace pomnet::record
