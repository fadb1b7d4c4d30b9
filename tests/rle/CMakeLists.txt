# Tests for pomnet::rle and pomnet::rle_cv, and the decoder fuzzer.
pomnet_test(NAME test_rle SOURCES rle_test.cpp DEPS pomnet::rle)
pomnet_test(NAME test_rle_cv SOURCES rle_cv_test.cpp
  DEPS pomnet::rle_cv opencv_imgproc opencv_imgcodecs)

# libFuzzer target for the decoder (cmake/PomnetFuzz.cmake).
pomnet_fuzz_test(NAME rle_fuzz_decode MAX_LEN 1024
  SOURCES fuzz_decode.cpp ${CMAKE_SOURCE_DIR}/common/rle/src/rle.cpp
  DEPENDS ${CMAKE_SOURCE_DIR}/common/rle/include/pomnet/rle.hpp
    ${CMAKE_SOURCE_DIR}/common/core/include/pomnet/status.hpp)
