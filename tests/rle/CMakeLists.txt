# Tests for pomnet::rle and pomnet::rle_cv, and the decoder fuzzer.
pomnet_test(NAME test_rle SOURCES rle_test.cpp DEPS pomnet::rle)
pomnet_test(NAME test_rle_cv SOURCES rle_cv_test.cpp
  DEPS pomnet::rle_cv opencv_imgproc opencv_imgcodecs)

# libFuzzer target for the decoder, compiled by clang++ straight from the pure
# sources (the rest of the tree is built by g++). A short run over the
# checked-in corpus (tests/rle/corpus) is a ctest test; new inputs it finds go
# to the build tree, never into the source tree.
find_program(CLANGXX clang++)
if(CLANGXX AND NOT DEFINED POMNET_RLE_FUZZER_WORKS)
  set(_probe_dir "${CMAKE_CURRENT_BINARY_DIR}/fuzz_probe")
  file(WRITE "${_probe_dir}/probe.cpp"
    "#include <cstddef>\n#include <cstdint>\n"
    "extern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }\n")
  execute_process(
    COMMAND "${CLANGXX}" -std=c++20 -fsanitize=fuzzer,address,undefined probe.cpp -o probe
    WORKING_DIRECTORY "${_probe_dir}" RESULT_VARIABLE _probe_rc OUTPUT_QUIET ERROR_QUIET)
  if(_probe_rc EQUAL 0)
    set(POMNET_RLE_FUZZER_WORKS ON CACHE INTERNAL "clang++ can build libFuzzer targets")
  else()
    set(POMNET_RLE_FUZZER_WORKS OFF CACHE INTERNAL "clang++ can build libFuzzer targets")
  endif()
endif()

if(CLANGXX AND POMNET_RLE_FUZZER_WORKS)
  set(_rle_dir "${CMAKE_SOURCE_DIR}/common/rle")
  set(_fuzzer "${CMAKE_CURRENT_BINARY_DIR}/rle_decode_fuzzer")
  add_custom_command(OUTPUT "${_fuzzer}"
    COMMAND "${CLANGXX}" -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined
      -fno-sanitize-recover=undefined -Wall -Wextra
      -I "${_rle_dir}/include" -I "${CMAKE_SOURCE_DIR}/common/core/include"
      "${CMAKE_CURRENT_SOURCE_DIR}/fuzz_decode.cpp" "${_rle_dir}/src/rle.cpp" -o "${_fuzzer}"
    DEPENDS fuzz_decode.cpp "${_rle_dir}/src/rle.cpp" "${_rle_dir}/include/pomnet/rle.hpp"
      "${CMAKE_SOURCE_DIR}/common/core/include/pomnet/status.hpp"
    COMMENT "Building the RLE decoder fuzzer with clang++"
    VERBATIM)
  add_custom_target(fuzz_rle_decode ALL DEPENDS "${_fuzzer}")

  set(_found "${CMAKE_CURRENT_BINARY_DIR}/fuzz_corpus")
  add_test(NAME rle_fuzz_corpus_dir COMMAND "${CMAKE_COMMAND}" -E make_directory "${_found}")
  set_tests_properties(rle_fuzz_corpus_dir PROPERTIES FIXTURES_SETUP rle_fuzz)
  add_test(NAME rle_fuzz_decode
    COMMAND "${_fuzzer}" -max_total_time=5 -max_len=1024 -timeout=10 -rss_limit_mb=2048
      "-artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/fuzz-" "${_found}"
      "${CMAKE_CURRENT_SOURCE_DIR}/corpus")
  set_tests_properties(rle_fuzz_decode PROPERTIES FIXTURES_REQUIRED rle_fuzz TIMEOUT 120)
else()
  message(STATUS "rle: clang++ with libFuzzer not found; the fuzz test is skipped")
  add_test(NAME rle_fuzz_decode COMMAND "${CMAKE_COMMAND}" -E echo
    "rle_fuzz_decode skipped: clang++ with -fsanitize=fuzzer (libclang-rt-dev) not found")
  set_tests_properties(rle_fuzz_decode PROPERTIES SKIP_REGULAR_EXPRESSION "skipped")
endif()
