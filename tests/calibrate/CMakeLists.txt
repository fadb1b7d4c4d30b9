# pomnet calibrate and pomnet import --calibration, run in-process on files
# in a temporary directory. The real-photo tests use OpenCV's sample
# chessboards from Debian's opencv-doc and skip without them.
pomnet_test(NAME test_calibrate
  SOURCES test_intrinsics.cpp test_extrinsics.cpp test_import_calibration.cpp
  DEPS pomnet_tool_calibrate pomnet_tool_import pomnet::config pomnet::geometry
       opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio opencv_calib3d)

# libFuzzer target for calibration files of other tools (OpenCV FileStorage
# YAML/XML/JSON, Wildtrack pairs; cmake/PomnetFuzz.cmake). Seeds: OpenCV's
# sample calibrations from opencv-doc, JSON and a Wildtrack pair.
pomnet_fuzz_test(NAME calibrate_fuzz_calibration_file MAX_LEN 8192
  SOURCES fuzz_calibration.cpp ${CMAKE_SOURCE_DIR}/tools/import/calibration_file.cpp
  INCLUDES ${CMAKE_SOURCE_DIR}/tools/import ${OpenCV_INCLUDE_DIRS}
  LIBS $<TARGET_FILE:opencv_calib3d> $<TARGET_FILE:opencv_core>
  DEPENDS ${CMAKE_SOURCE_DIR}/tools/import/calibration_file.hpp)
