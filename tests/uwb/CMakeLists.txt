# Tests for edge-uwb: the pure core, the gateway over real sockets with a DDS
# subscriber, the real executable, and the parser fuzzer.
pomnet_test(NAME uwb_core_test SOURCES uwb_core_test.cpp DEPS pomnet::edge_uwb)
pomnet_test(NAME uwb_gateway_test SOURCES uwb_gateway_test.cpp DEPS pomnet::edge_uwb_dds)
pomnet_test(NAME uwb_exe_test SOURCES uwb_exe_test.cpp DEPS pomnet::edge_uwb_dds)
target_compile_definitions(uwb_exe_test PRIVATE POMNET_EDGE_UWB_EXE="$<TARGET_FILE:pomnet-edge-uwb>")
add_dependencies(uwb_exe_test pomnet-edge-uwb)

# libFuzzer target for the packet and line parsers (cmake/PomnetFuzz.cmake).
pomnet_fuzz_test(NAME uwb_fuzz_parse MAX_LEN 256
  SOURCES fuzz_parse.cpp ${CMAKE_SOURCE_DIR}/edge-uwb/src/parse.cpp
  DEPENDS ${CMAKE_SOURCE_DIR}/edge-uwb/include/pomnet/edge_uwb/parse.hpp
    ${CMAKE_SOURCE_DIR}/common/core/include/pomnet/clock.hpp)

# libFuzzer target for the TCP text stream: LineFramer + parse_line.
pomnet_fuzz_test(NAME uwb_fuzz_tcp_lines MAX_LEN 8192 CORPUS corpus_tcp
  SOURCES fuzz_tcp_lines.cpp ${CMAKE_SOURCE_DIR}/edge-uwb/src/parse.cpp
  DEPENDS ${CMAKE_SOURCE_DIR}/edge-uwb/include/pomnet/edge_uwb/parse.hpp
    ${CMAKE_SOURCE_DIR}/common/core/include/pomnet/clock.hpp)
