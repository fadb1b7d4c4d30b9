#include "pomnet/dds/log_level_option.hpp"

#include "pomnet/dds/logging.hpp"

namespace pomnet::dds {

CLI::Option* add_log_level_option(CLI::App& app, spdlog::level::level_enum& level) {
  const auto current = spdlog::level::to_string_view(level);
  return options::add_parsed(
      app, "--log-level", "LEVEL", "trace, debug, info, warn, error, critical or off",
      [&level](const std::string& v) {
        const auto l = parse_log_level(v);
        if (!l) return Status::error("needs trace, debug, info, warn, error, critical or off, not '" + v + "'");
        level = *l;
        return Status::ok_status();
      },
      std::string(current.data(), current.size()));
}

}  // namespace pomnet::dds
