#pragma once
// One spdlog logger per process, on stderr:
//   2024-05-01T12:00:00.123 info  [edge-uwb] message
// init_logging() makes it the default logger, so spdlog::info(...) anywhere in
// the process goes there. Pure libraries never log; adapters and mains do.

#include <optional>
#include <string_view>

#include <spdlog/common.h>

namespace pomnet::dds {

void init_logging(std::string_view process_name,
                  spdlog::level::level_enum level = spdlog::level::info);

// "trace", "debug", "info", "warn", "error", "critical", "off"; nullopt otherwise.
std::optional<spdlog::level::level_enum> parse_log_level(std::string_view name);

}  // namespace pomnet::dds
