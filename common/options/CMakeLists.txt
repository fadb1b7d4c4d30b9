# pomnet::options — the command-line layer of every executable and subcommand,
# on CLI11 (header-only, libcli11-dev): conventions (--help, --version, exit
# codes, defaults in the help), value checks, durations, HOST:PORT. Pure: no
# DDS (the DDS participant options are in pomnet::dds, participant_options.hpp).
find_path(POMNET_CLI11_INCLUDE CLI/CLI.hpp REQUIRED)
pomnet_library(NAME options SOURCES src/options.cpp PUBLIC_DEPS pomnet::core)
if(NOT POMNET_CLI11_INCLUDE STREQUAL "/usr/include")
  target_include_directories(pomnet_options SYSTEM PUBLIC ${POMNET_CLI11_INCLUDE})
endif()
target_compile_definitions(pomnet_options PRIVATE POMNET_VERSION_STRING="${PROJECT_VERSION}")
