#pragma once
// --log-level LEVEL for the processes that log (init_logging, logging.hpp).

#include <spdlog/common.h>

#include "pomnet/options/options.hpp"

namespace pomnet::dds {

// trace, debug, info, warn, error, critical, off.
CLI::Option* add_log_level_option(CLI::App& app, spdlog::level::level_enum& level);

}  // namespace pomnet::dds
