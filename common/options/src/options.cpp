#include "pomnet/options/options.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>

#ifndef POMNET_VERSION_STRING
#define POMNET_VERSION_STRING "unknown"
#endif

namespace pomnet::options {

namespace {

// "usage: NAME USAGE", the description, the option groups, the footer; each
// option as "  --name METAVAR   description (default X)".
class Formatter : public CLI::Formatter {
  static bool is_flag(const CLI::Option* opt) { return opt->get_expected_max() == 0 || opt->get_type_size() == 0; }

 public:
  explicit Formatter(std::string usage) : usage_(std::move(usage)) { column_width(26); }

  std::string make_usage(const CLI::App* app, std::string name) const override {
    if (usage_.empty()) return CLI::Formatter::make_usage(app, std::move(name));
    return "usage: " + name + " " + usage_ + "\n";
  }

  std::string make_help(const CLI::App* app, std::string name, CLI::AppFormatMode mode) const override {
    if (mode == CLI::AppFormatMode::Sub) return make_expanded(app);
    std::string out = make_usage(app, name.empty() ? app->get_name() : name);
    const std::string description = app->get_description();
    if (!description.empty()) out += "\n" + description + (description.back() == '\n' ? "" : "\n");
    if (const std::string p = make_positionals(app); !p.empty()) out += "\n" + p;
    if (const std::string g = make_groups(app, mode); !g.empty()) out += "\n" + g;
    out += make_subcommands(app, mode);  // "\nSubcommands:\n..."
    out += "\n" + make_footer(app);
    return out;
  }

  // "Group:" and its options; make_groups puts a blank line between groups.
  std::string make_group(std::string group, bool is_positional, std::vector<const CLI::Option*> opts) const override {
    std::string out = group + ":\n";
    for (const CLI::Option* opt : opts) out += make_option(opt, is_positional);
    return out;
  }

  std::string make_option_opts(const CLI::Option* opt) const override {
    if (!opt->get_option_text().empty()) return " " + opt->get_option_text();
    if (is_flag(opt)) return {};
    std::string type = opt->get_type_name();
    type = type.substr(0, type.find(':'));
    if (type.empty()) type = "VALUE";
    return " " + type;
  }

  std::string make_option_desc(const CLI::Option* opt) const override {
    std::string desc = opt->get_description();
    if (is_flag(opt) || opt->get_positional()) return desc;
    const std::string def = opt->get_default_str();
    if (def.empty() || def == "[]" || desc.find("default") != std::string::npos) return desc;
    return desc + " (default " + def + ")";
  }

 private:
  std::string usage_;
};

// "needs a ..., not 'x'" as a validator message.
std::string not_this(const std::string& want, const std::string& value) {
  return "needs " + want + ", not '" + value + "'";
}

std::optional<double> finite_number(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string shortest(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// "2", "0.5", "1e3" rather than CLI11's "2.000000".
std::string number_text(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// CLI11's "--x: 1 required INT:INT in [1 - 9] missing" as "--x needs a value".
std::string one_line(const CLI::ParseError& e) {
  std::string what = e.what();
  if (e.get_name() == "ArgumentMismatch") {
    const auto colon = what.find(": ");
    if (colon != std::string::npos && what.find("required") != std::string::npos &&
        what.find("missing") != std::string::npos) {
      what = what.substr(0, colon) + " needs a value";
    }
  }
  for (auto& c : what)
    if (c == '\n') c = ' ';
  return what;
}

}  // namespace

void setup(CLI::App& app, std::string usage, std::string footer) {
  app.formatter(std::make_shared<Formatter>(std::move(usage)));
  app.option_defaults()->always_capture_default();
  app.set_help_flag("-h,--help", "this text");
  app.set_version_flag("--version", std::string(app.get_name()) + " (pomnet " POMNET_VERSION_STRING ")",
                       "the version, then exit");
  if (!footer.empty() && footer.back() != '\n') footer += "\n";
  app.footer(footer + kExitCodesHelp);
}

std::string help(const CLI::App& app) { return app.help(); }

Outcome try_parse(CLI::App& app, int argc, const char* const* argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    return {Outcome::Kind::kHelp, app.help()};
  } catch (const CLI::CallForAllHelp&) {
    return {Outcome::Kind::kHelp, app.help("", CLI::AppFormatMode::All)};
  } catch (const CLI::CallForVersion& e) {
    return {Outcome::Kind::kVersion, std::string(e.what()) + "\n"};
  } catch (const CLI::RequiredError& e) {
    // CLI11 checks what is required before what is unknown: name a mistyped
    // option first, it is the likelier cause.
    const auto unknown = app.remaining();
    if (!unknown.empty()) {
      std::string list;
      for (const auto& u : unknown) list += (list.empty() ? "" : " ") + u;
      return {Outcome::Kind::kError, "unknown option or argument: " + list};
    }
    return {Outcome::Kind::kError, one_line(e)};
  } catch (const CLI::ParseError& e) {
    return {Outcome::Kind::kError, one_line(e)};
  }
  return {};
}

std::optional<int> parse(CLI::App& app, int argc, const char* const* argv) {
  return report(try_parse(app, argc, argv), app.get_name());
}

std::optional<int> report(const Outcome& o, const std::string& name) {
  switch (o.kind) {
    case Outcome::Kind::kGoOn:
      return std::nullopt;
    case Outcome::Kind::kHelp:
    case Outcome::Kind::kVersion:
      std::fputs(o.text.c_str(), stdout);
      return kExitOk;
    case Outcome::Kind::kError:
      break;
  }
  std::fprintf(stderr, "%s: %s (see --help)\n", name.c_str(), o.text.c_str());
  return kExitUsage;
}

CLI::Validator whole(long long low, long long high) {
  const std::string want = "a whole number from " + std::to_string(low) + " to " + std::to_string(high);
  return CLI::Validator(
      [low, high, want](std::string& s) -> std::string {
        long long v = 0;
        const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
        if (s.empty() || ec != std::errc() || end != s.data() + s.size() || v < low || v > high)
          return not_this(want, s);
        return {};
      },
      "");
}

CLI::Validator number(double low, double high, bool open_low) {
  const std::string want = open_low ? "a number > " + number_text(low) + " and <= " + number_text(high)
                                    : "a number from " + number_text(low) + " to " + number_text(high);
  return CLI::Validator(
      [low, high, open_low, want](std::string& s) -> std::string {
        const auto v = finite_number(s);
        if (!v || *v < low || *v > high || (open_low && *v == low)) return not_this(want, s);
        return {};
      },
      "");
}

CLI::Validator positive() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        const auto v = finite_number(s);
        if (!v || !(*v > 0)) return not_this("a number > 0", s);
        return {};
      },
      "");
}

CLI::Validator non_negative() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        const auto v = finite_number(s);
        if (!v || *v < 0) return not_this("a number >= 0", s);
        return {};
      },
      "");
}

CLI::Validator one_of(std::vector<std::string> choices) {
  std::string want;
  for (const auto& c : choices) want += (want.empty() ? "" : ", ") + c;
  return CLI::Validator(
      [choices, want](std::string& s) -> std::string {
        for (const auto& c : choices)
          if (c == s) return {};
        return not_this("one of " + want, s);
      },
      "");
}

CLI::Validator host_port() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        const auto colon = s.rfind(':');
        if (colon == std::string::npos || colon == 0) return not_this("HOST:PORT", s);
        const std::string port = s.substr(colon + 1);
        int p = 0;
        const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), p);
        if (port.empty() || ec != std::errc() || end != port.data() + port.size() || p < 1 || p > 65535)
          return not_this("HOST:PORT with a port from 1 to 65535", s);
        return {};
      },
      "");
}

CLI::Validator existing_file() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        std::error_code ec;
        if (!std::filesystem::is_regular_file(s, ec)) return "no such file: '" + s + "'";
        return {};
      },
      "");
}

Result<double> seconds_from_text(std::string_view text) {
  const std::string s(text);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end == s.c_str() || errno == ERANGE || !std::isfinite(v))
    return Status::error("needs seconds (1.5, 1.5s, 250ms, 20us, 2m, 1h), not '" + s + "'");
  const std::string unit(end);
  double scale = 1;
  if (unit.empty() || unit == "s") scale = 1;
  else if (unit == "ms") scale = 1e-3;
  else if (unit == "us") scale = 1e-6;
  else if (unit == "m" || unit == "min") scale = 60;
  else if (unit == "h") scale = 3600;
  else return Status::error("unknown unit '" + unit + "' in '" + s + "' (s, ms, us, m or h)");
  return v * scale;
}

CLI::Option* add_seconds(CLI::App& app, const std::string& name, double& seconds, const std::string& help,
                         double low, double high) {
  auto* opt = app.add_option(name, seconds, help);
  opt->option_text("S");
  opt->default_str(number_text(seconds));
  opt->transform(CLI::Validator(
      [low, high](std::string& s) -> std::string {
        auto v = seconds_from_text(s);
        if (!v) return v.error();
        if (*v < low || *v > high)
          return "needs seconds from " + number_text(low) + " to " + number_text(high) + ", not '" + s + "'";
        s = shortest(*v);
        return {};
      },
      ""));
  return opt;
}

CLI::Option* add_parsed(CLI::App& app, const std::string& name, const std::string& metavar,
                        const std::string& help, std::function<Status(const std::string&)> set,
                        const std::string& default_text) {
  // The option's own name for messages: its longest spelling.
  std::string label = name.substr(name.rfind(',') + 1);
  auto* opt = app.add_option_function<std::string>(
      name,
      [set = std::move(set), label](const std::string& v) {
        Status s = Status::ok_status();
        try {
          s = set(v);
        } catch (const std::invalid_argument& e) {
          s = Status::error(e.what());
        }
        if (!s.ok()) throw CLI::ValidationError(label, s.message);
      },
      help);
  opt->option_text(metavar);
  if (!default_text.empty()) opt->default_str(default_text);
  return opt;
}

CLI::Option* add_list(CLI::App& app, const std::string& name, const std::string& metavar,
                      std::vector<std::string>& target, const std::string& help) {
  std::string current;
  for (const auto& t : target) current += (current.empty() ? "" : ",") + t;
  std::string label = name.substr(name.rfind(',') + 1);
  auto* opt = app.add_option_function<std::vector<std::string>>(
      name,
      [&target, label](const std::vector<std::string>& items) {
        std::vector<std::string> kept;
        for (const auto& i : items)
          if (!i.empty()) kept.push_back(i);
        if (kept.empty()) throw CLI::ValidationError(label, "needs a list of one or more " + label.substr(2));
        target = std::move(kept);
      },
      help);
  opt->delimiter(',');
  opt->option_text(metavar);
  if (!current.empty()) opt->default_str(current);
  return opt;
}

}  // namespace pomnet::options
