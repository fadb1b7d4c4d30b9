# Tests for edge-uwb: the pure core, the gateway over real sockets with a DDS
# subscriber, the real executable, and the parser fuzzer.
pomnet_test(NAME uwb_core_test SOURCES uwb_core_test.cpp DEPS pomnet::edge_uwb)
pomnet_test(NAME uwb_gateway_test SOURCES uwb_gateway_test.cpp DEPS pomnet::edge_uwb_dds)
pomnet_test(NAME uwb_exe_test SOURCES uwb_exe_test.cpp DEPS pomnet::edge_uwb_dds)
target_compile_definitions(uwb_exe_test PRIVATE POMNET_EDGE_UWB_EXE="$<TARGET_FILE:pomnet-edge-uwb>")
add_dependencies(uwb_exe_test pomnet-edge-uwb)

# libFuzzer target for the packet and line parsers, compiled by clang++
# straight from the pure source (as tests/rle does for the RLE decoder). A
# short run over the checked-in corpus is a ctest test; what it finds goes to
# the build tree.
find_program(CLANGXX clang++)
if(CLANGXX AND NOT DEFINED POMNET_UWB_FUZZER_WORKS)
  set(_probe_dir "${CMAKE_CURRENT_BINARY_DIR}/fuzz_probe")
  file(WRITE "${_probe_dir}/probe.cpp"
    "#include <cstddef>\n#include <cstdint>\n"
    "extern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }\n")
  execute_process(
    COMMAND "${CLANGXX}" -std=c++20 -fsanitize=fuzzer,address,undefined probe.cpp -o probe
    WORKING_DIRECTORY "${_probe_dir}" RESULT_VARIABLE _probe_rc OUTPUT_QUIET ERROR_QUIET)
  if(_probe_rc EQUAL 0)
    set(POMNET_UWB_FUZZER_WORKS ON CACHE INTERNAL "clang++ can build libFuzzer targets")
  else()
    set(POMNET_UWB_FUZZER_WORKS OFF CACHE INTERNAL "clang++ can build libFuzzer targets")
  endif()
endif()

if(CLANGXX AND POMNET_UWB_FUZZER_WORKS)
  set(_uwb_dir "${CMAKE_SOURCE_DIR}/edge-uwb")
  set(_fuzzer "${CMAKE_CURRENT_BINARY_DIR}/uwb_parse_fuzzer")
  add_custom_command(OUTPUT "${_fuzzer}"
    COMMAND "${CLANGXX}" -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined
      -fno-sanitize-recover=undefined -Wall -Wextra
      -I "${_uwb_dir}/include" -I "${CMAKE_SOURCE_DIR}/common/core/include"
      "${CMAKE_CURRENT_SOURCE_DIR}/fuzz_parse.cpp" "${_uwb_dir}/src/parse.cpp" -o "${_fuzzer}"
    DEPENDS fuzz_parse.cpp "${_uwb_dir}/src/parse.cpp" "${_uwb_dir}/include/pomnet/edge_uwb/parse.hpp"
      "${CMAKE_SOURCE_DIR}/common/core/include/pomnet/clock.hpp"
    COMMENT "Building the edge-uwb parser fuzzer with clang++"
    VERBATIM)
  add_custom_target(fuzz_uwb_parse ALL DEPENDS "${_fuzzer}")

  set(_found "${CMAKE_CURRENT_BINARY_DIR}/fuzz_corpus")
  add_test(NAME uwb_fuzz_corpus_dir COMMAND "${CMAKE_COMMAND}" -E make_directory "${_found}")
  set_tests_properties(uwb_fuzz_corpus_dir PROPERTIES FIXTURES_SETUP uwb_fuzz)
  add_test(NAME uwb_fuzz_parse
    COMMAND "${_fuzzer}" -max_total_time=5 -max_len=256 -timeout=10 -rss_limit_mb=2048
      "-artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/fuzz-" "${_found}"
      "${CMAKE_CURRENT_SOURCE_DIR}/corpus")
  set_tests_properties(uwb_fuzz_parse PROPERTIES FIXTURES_REQUIRED uwb_fuzz TIMEOUT 120)
else()
  message(STATUS "uwb: clang++ with libFuzzer not found; the fuzz test is skipped")
  add_test(NAME uwb_fuzz_parse COMMAND "${CMAKE_COMMAND}" -E echo
    "uwb_fuzz_parse skipped: clang++ with -fsanitize=fuzzer (libclang-rt-dev) not found")
  set_tests_properties(uwb_fuzz_parse PROPERTIES SKIP_REGULAR_EXPRESSION "skipped")
endif()
