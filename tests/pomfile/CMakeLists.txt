pomnet_test(NAME test_pomfile SOURCES pom_file_test.cpp DEPS pomnet::pomfile)

# libFuzzer target for .pom files (cmake/PomnetFuzz.cmake).
pomnet_fuzz_test(NAME pomfile_fuzz_parse MAX_LEN 4096
  SOURCES fuzz_pom.cpp ${CMAKE_SOURCE_DIR}/common/pomfile/src/pom_file.cpp
  INCLUDES ${CMAKE_SOURCE_DIR}/common/pomfile/include
  DEPENDS ${CMAKE_SOURCE_DIR}/common/pomfile/include/pomnet/pom_file.hpp
    ${CMAKE_SOURCE_DIR}/common/core/include/pomnet/pom_rect.hpp
    ${CMAKE_SOURCE_DIR}/common/core/include/pomnet/status.hpp)
