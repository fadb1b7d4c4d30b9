# POMNET_PURE_ONLY: only the pure libraries (core, rle, pomfile, mcap, pom,
# align) and their unit tests, with nothing of OpenCV, Protobuf, Fast DDS or
# spdlog found or needed: what deploy/cross-arm64.sh cross-builds and runs
# under qemu-user. Included from the top-level CMakeLists.txt, which returns
# after it.
add_subdirectory(common/core)
add_subdirectory(common/rle)  # (pomnet::rle_cv is defined, needs OpenCV, and is never built here)
add_subdirectory(common/pomfile)
add_subdirectory(common/mcap)
add_subdirectory(fusion-server/pom)
add_subdirectory(fusion-server/align)

if(POMNET_BUILD_TESTS)
  enable_testing()
  # Tests listed and run through CMAKE_CROSSCOMPILING_EMULATOR: more time.
  set(POMNET_TEST_DISCOVERY_TIMEOUT 300)
  set(POMNET_TEST_TIMEOUT 900)
  include(PomnetTest)
  function(pomnet_fuzz_test)  # the fuzzers need the host's clang and libFuzzer: left out
  endfunction()
  add_subdirectory(tests/core)
  add_subdirectory(tests/pomfile)
  add_subdirectory(tests/pom)  # (test_pom_reference needs the pomnet executable: left out)
  add_subdirectory(tests/align)
  # tests/rle and tests/record hold OpenCV and DDS tests too: only their pure ones.
  pomnet_test(NAME test_rle SOURCES tests/rle/rle_test.cpp DEPS pomnet::rle)
  pomnet_test(NAME mcap_test SOURCES tests/record/mcap_test.cpp DEPS pomnet::mcap)
  # The targets deploy/cross-arm64.sh builds.
  add_custom_target(pomnet_pure_tests DEPENDS test_core test_rle test_pomfile test_pom test_align mcap_test)
endif()
