# pomnet_fuzz_test(NAME test SOURCES a.cpp ... [DEPENDS file ...] [MAX_LEN n]
#                  [CORPUS dir] [INCLUDES dir ...] [LIBS -lx ...] [TARGETS target ...])
# A libFuzzer target compiled by clang++ straight from pure sources (the rest
# of the tree is built by g++), and a ctest `test` that runs it for 5 s over
# the checked-in corpus (CORPUS, default the calling folder's corpus/). New
# inputs it finds go to the build tree, never into the source tree.
# INCLUDES: more include folders (the tree's common/core, common/rle and
# edge-uwb ones always); LIBS: link arguments (system libraries such as
# -lzstd, -lprotobuf, -lopencv_core); TARGETS: targets that must be built
# first, e.g. the one generating protobuf sources named in SOURCES (from the
# build tree). Without a working clang++ libFuzzer, the test is registered
# as skipped, with a message.
find_program(CLANGXX clang++)
if(CLANGXX AND NOT DEFINED POMNET_FUZZER_WORKS)
  set(_probe_dir "${CMAKE_BINARY_DIR}/fuzz_probe")
  file(WRITE "${_probe_dir}/probe.cpp"
    "#include <cstddef>\n#include <cstdint>\n"
    "extern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }\n")
  execute_process(
    COMMAND "${CLANGXX}" -std=c++20 -fsanitize=fuzzer,address,undefined probe.cpp -o probe
    WORKING_DIRECTORY "${_probe_dir}" RESULT_VARIABLE _probe_rc OUTPUT_QUIET ERROR_QUIET)
  if(_probe_rc EQUAL 0)
    set(POMNET_FUZZER_WORKS ON CACHE INTERNAL "clang++ can build libFuzzer targets")
  else()
    set(POMNET_FUZZER_WORKS OFF CACHE INTERNAL "clang++ can build libFuzzer targets")
  endif()
endif()

function(pomnet_fuzz_test)
  cmake_parse_arguments(ARG "" "NAME;MAX_LEN;CORPUS" "SOURCES;DEPENDS;INCLUDES;LIBS;TARGETS" ${ARGN})
  if(NOT ARG_MAX_LEN)
    set(ARG_MAX_LEN 1024)
  endif()
  if(NOT ARG_CORPUS)
    set(ARG_CORPUS "${CMAKE_CURRENT_SOURCE_DIR}/corpus")
  endif()
  get_filename_component(corpus "${ARG_CORPUS}" ABSOLUTE)
  if(NOT (CLANGXX AND POMNET_FUZZER_WORKS))
    message(STATUS "${ARG_NAME}: clang++ with libFuzzer not found; the fuzz test is skipped")
    add_test(NAME ${ARG_NAME} COMMAND "${CMAKE_COMMAND}" -E echo
      "${ARG_NAME} skipped: clang++ with -fsanitize=fuzzer (libclang-rt-dev) not found")
    set_tests_properties(${ARG_NAME} PROPERTIES SKIP_REGULAR_EXPRESSION "skipped")
    return()
  endif()
  set(fuzzer "${CMAKE_CURRENT_BINARY_DIR}/${ARG_NAME}_fuzzer")
  set(sources)
  foreach(s IN LISTS ARG_SOURCES)
    get_filename_component(abs "${s}" ABSOLUTE)
    list(APPEND sources "${abs}")
  endforeach()
  set(includes)
  foreach(d IN LISTS ARG_INCLUDES)
    get_filename_component(abs "${d}" ABSOLUTE)
    list(APPEND includes -I "${abs}")
  endforeach()
  add_custom_command(OUTPUT "${fuzzer}"
    COMMAND "${CLANGXX}" -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined
      -fno-sanitize-recover=undefined -Wall -Wextra
      -I "${CMAKE_SOURCE_DIR}/common/core/include" -I "${CMAKE_SOURCE_DIR}/common/rle/include"
      -I "${CMAKE_SOURCE_DIR}/edge-uwb/include" ${includes}
      "-DPOMNET_SOURCE_DIR=\"${CMAKE_SOURCE_DIR}\""
      ${sources} ${ARG_LIBS} -o "${fuzzer}"
    DEPENDS ${sources} ${ARG_DEPENDS}
    COMMENT "Building the ${ARG_NAME} fuzzer with clang++"
    VERBATIM)
  add_custom_target(${ARG_NAME}_fuzzer_build ALL DEPENDS "${fuzzer}")
  if(ARG_TARGETS)
    add_dependencies(${ARG_NAME}_fuzzer_build ${ARG_TARGETS})
  endif()
  set(found "${CMAKE_CURRENT_BINARY_DIR}/${ARG_NAME}_corpus")
  add_test(NAME ${ARG_NAME}_corpus_dir COMMAND "${CMAKE_COMMAND}" -E make_directory "${found}")
  set_tests_properties(${ARG_NAME}_corpus_dir PROPERTIES FIXTURES_SETUP ${ARG_NAME}_fixture)
  add_test(NAME ${ARG_NAME}
    COMMAND "${fuzzer}" -max_total_time=5 -max_len=${ARG_MAX_LEN} -timeout=10 -rss_limit_mb=2048
      "-artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/${ARG_NAME}-" "${found}"
      "${corpus}")
  set_tests_properties(${ARG_NAME} PROPERTIES FIXTURES_REQUIRED ${ARG_NAME}_fixture TIMEOUT 120)
endfunction()
