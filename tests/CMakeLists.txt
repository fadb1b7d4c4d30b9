find_package(GTest REQUIRED)
include(GoogleTest)
include(PomnetFuzz)

# pomnet_test(NAME name SOURCES ... DEPS ...): one gtest executable, each test
# registered with ctest. Tests find the shared reference data through
# POMNET_SHARED_DIR and the source tree through POMNET_SOURCE_DIR.
function(pomnet_test)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main pomnet_warnings)
  target_compile_definitions(${ARG_NAME} PRIVATE
    POMNET_SHARED_DIR="${POMNET_SHARED_DIR}"
    POMNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    POMNET_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(${ARG_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

add_subdirectory(core)
add_subdirectory(options)
add_subdirectory(rle)
add_subdirectory(geometry)
add_subdirectory(config)
add_subdirectory(pomfile)
add_subdirectory(pom)
add_subdirectory(dds)
add_subdirectory(sim)
add_subdirectory(eval)
add_subdirectory(track)
add_subdirectory(uwb)
add_subdirectory(align)
add_subdirectory(fusion)
add_subdirectory(edge_camera)
add_subdirectory(record)
add_subdirectory(calibrate)
add_subdirectory(deploy)
add_subdirectory(view)
