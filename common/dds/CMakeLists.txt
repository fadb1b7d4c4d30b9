# pomnet::status_registry — counters, gauges, errors and state of a process;
# no DDS, so pure code may link it to count its drops.
pomnet_library(NAME status_registry SOURCES src/status_registry.cpp PUBLIC_DEPS Threads::Threads)

# tinyxml2 comes with Fast DDS (libfastrtps-dev depends on libtinyxml2-dev).
find_library(POMNET_TINYXML2 tinyxml2 REQUIRED)

# pomnet::dds_options — ParticipantOptions and the --profile/--profile-name/
# --domain options (header only, no Fast DDS: pure option parsers use it).
add_library(pomnet_dds_options INTERFACE)
add_library(pomnet::dds_options ALIAS pomnet_dds_options)
target_include_directories(pomnet_dds_options INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(pomnet_dds_options INTERFACE pomnet::options)

# pomnet::dds — Fast DDS helpers: logging, participants from XML profiles,
# topic names and QoS, room partitions, typed writers/readers, clean shutdown,
# the NodeStatus reporter.
pomnet_library(NAME dds
  SOURCES
    src/logging.cpp
    src/qos.cpp
    src/partition.cpp
    src/participant.cpp
    src/log_level_option.cpp
    src/endpoint.cpp
    src/shutdown.cpp
    src/status_reporter.cpp
  PRIVATE_DEPS ${POMNET_TINYXML2}
  PUBLIC_DEPS pomnet::idl pomnet::core pomnet::dds_options pomnet::status_registry fastrtps fastcdr spdlog::spdlog Threads::Threads)
