# edge-uwb: the UWB gateway (issue 6).
# pomnet::edge_uwb_parse — the packet and line parsers alone (standard library
#   only; the fuzzer in tests/uwb compiles src/parse.cpp with clang++).
# pomnet::edge_uwb — core (transform, validation) and the input loop; no DDS.
# pomnet::edge_uwb_dds — the DDS sink. pomnet::edge_uwb_app — the process (options,
#   configure, run, stop). pomnet-edge-uwb — its thin main.
pomnet_library(NAME edge_uwb_parse SOURCES src/parse.cpp PUBLIC_DEPS pomnet::core)
pomnet_library(NAME edge_uwb
  SOURCES src/core.cpp src/gateway.cpp
  PUBLIC_DEPS pomnet::edge_uwb_parse pomnet::config pomnet::status_registry pomnet::core)
pomnet_library(NAME edge_uwb_dds SOURCES src/dds_sink.cpp PUBLIC_DEPS pomnet::edge_uwb pomnet::dds)

pomnet_library(NAME edge_uwb_app SOURCES src/app.cpp
  PUBLIC_DEPS pomnet::edge_uwb_dds pomnet::options pomnet::dds spdlog::spdlog PRIVATE_DEPS pomnet::config)

add_executable(pomnet-edge-uwb main.cpp)
target_link_libraries(pomnet-edge-uwb PRIVATE pomnet::edge_uwb_app pomnet_warnings)
install(TARGETS pomnet-edge-uwb RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
