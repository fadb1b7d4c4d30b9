#include "pomnet/record/option_parser.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

#include "pomnet/record/record_common.hpp"

namespace pomnet::record {

double parse_number(const std::string& option, const std::string& text, OptionParser::NumberRule rule) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  const bool ok = end != text.c_str() && *end == '\0' && std::isfinite(v) &&
                  (rule == OptionParser::kPositive ? v > 0 : v >= 0);
  if (!ok)
    throw std::invalid_argument(option + ": expected a " +
                                (rule == OptionParser::kPositive ? "positive" : "non-negative") + " number, got \"" +
                                text + "\"");
  return v;
}

OptionParser::OptionParser(std::string command, std::string usage, std::string description)
    : command_(std::move(command)), usage_(std::move(usage)), description_(std::move(description)) {}

OptionParser& OptionParser::value(std::string name, std::string metavar, std::string help,
                                  std::function<void(const std::string&)> set) {
  options_.push_back(Option{std::move(name), std::move(metavar), std::move(help), std::move(set), nullptr});
  return *this;
}

OptionParser& OptionParser::flag(std::string name, std::string help, bool& target) {
  options_.push_back(Option{std::move(name), "", std::move(help), nullptr, &target});
  return *this;
}

OptionParser& OptionParser::text(std::string name, std::string metavar, std::string help, std::string& target) {
  return value(std::move(name), std::move(metavar), std::move(help), [&target](const std::string& v) { target = v; });
}

OptionParser& OptionParser::number(std::string name, std::string metavar, std::string help, double& target,
                                   NumberRule rule) {
  const std::string n = name;
  return value(std::move(name), std::move(metavar), std::move(help),
               [&target, n, rule](const std::string& v) { target = parse_number(n, v, rule); });
}

OptionParser& OptionParser::list(std::string name, std::string metavar, std::string help,
                                 std::vector<std::string>& target) {
  const std::string n = name;
  return value(std::move(name), std::move(metavar), std::move(help), [&target, n](const std::string& v) {
    target = split_list(v);
    if (target.empty()) throw std::invalid_argument(n + ": empty list");
  });
}

OptionParser& OptionParser::positionals(std::string metavar, std::vector<std::string>& target) {
  positional_metavar_ = std::move(metavar);
  positionals_ = &target;
  return *this;
}

OptionParser& OptionParser::participant(dds::ParticipantOptions& target) {
  participant_ = &target;
  return *this;
}

bool OptionParser::parse(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::fputs(help().c_str(), stdout);
      return false;
    }
  }
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (participant_) {
      if (const int n = dds::parse_participant_option(argc, argv, i, *participant_); n > 0) {
        i += n - 1;
        continue;
      }
    }
    const Option* opt = nullptr;
    for (const auto& o : options_)
      if (o.name == a) opt = &o;
    if (opt && opt->flag) {
      *opt->flag = true;
    } else if (opt) {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value (" + opt->metavar + ")");
      opt->set(argv[++i]);
    } else if (a.size() > 1 && a[0] == '-') {
      throw std::invalid_argument("unknown option \"" + a + "\" (see " + command_ + " --help)");
    } else if (positionals_) {
      positionals_->push_back(a);
    } else {
      throw std::invalid_argument("unexpected argument \"" + a + "\" (see " + command_ + " --help)");
    }
  }
  return true;
}

std::string OptionParser::help() const {
  std::string out = "usage: " + command_ + " " + usage_ + "\n" + description_;
  if (!description_.empty() && description_.back() != '\n') out += "\n";
  auto line = [&out](const std::string& left, const std::string& help) {
    std::string l = "  " + left;
    // Help texts may hold several lines; continuation lines are indented.
    std::string text = help;
    std::size_t start = 0;
    bool first = true;
    while (start <= text.size()) {
      const std::size_t nl = text.find('\n', start);
      const std::string part = text.substr(start, nl == std::string::npos ? std::string::npos : nl - start);
      std::string lead = first ? l : std::string();
      if (lead.size() < 25) lead.resize(25, ' ');
      else if (first) lead += ' ';
      out += lead + part + "\n";
      first = false;
      if (nl == std::string::npos) break;
      start = nl + 1;
    }
  };
  for (const auto& o : options_) line(o.name + (o.metavar.empty() ? "" : " " + o.metavar), o.help);
  line("-h, --help", "this text");
  if (participant_) out += dds::kParticipantOptionsHelp;
  return out;
}

}  // namespace pomnet::record
