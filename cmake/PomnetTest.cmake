# pomnet_test(NAME name SOURCES ... DEPS ...): one gtest executable, each test
# registered with ctest. Tests find the shared reference data through
# POMNET_SHARED_DIR and the source tree through POMNET_SOURCE_DIR.
# POMNET_TEST_DISCOVERY_TIMEOUT / POMNET_TEST_TIMEOUT (seconds) default to 60 /
# 300; a cross build run under an emulator raises them.
find_package(GTest REQUIRED)
include(GoogleTest)
if(NOT DEFINED POMNET_TEST_DISCOVERY_TIMEOUT)
  set(POMNET_TEST_DISCOVERY_TIMEOUT 60)
endif()
if(NOT DEFINED POMNET_TEST_TIMEOUT)
  set(POMNET_TEST_TIMEOUT 300)
endif()
function(pomnet_test)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main pomnet_warnings)
  target_compile_definitions(${ARG_NAME} PRIVATE
    POMNET_SHARED_DIR="${POMNET_SHARED_DIR}"
    POMNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    POMNET_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(${ARG_NAME} DISCOVERY_TIMEOUT ${POMNET_TEST_DISCOVERY_TIMEOUT}
    PROPERTIES TIMEOUT ${POMNET_TEST_TIMEOUT})
endfunction()
