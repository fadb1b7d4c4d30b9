# pomnet calibrate and pomnet import --calibration, run in-process on files
# in a temporary directory. The real-photo tests use OpenCV's sample
# chessboards from Debian's opencv-doc and skip without them.
pomnet_test(NAME test_calibrate
  SOURCES test_intrinsics.cpp test_extrinsics.cpp test_import_calibration.cpp
  DEPS pomnet_tool_calibrate pomnet_tool_import pomnet::config pomnet::geometry
       opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio opencv_calib3d)
