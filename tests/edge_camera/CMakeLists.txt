# edge-camera: the pure core (sources, pipeline, loop, stats, options) and
# real footage (vtest.avi from opencv-doc; skipped when absent).
pomnet_test(NAME edge_camera_test
  SOURCES source_test.cpp frame_time_test.cpp pipeline_test.cpp background_test.cpp detector_test.cpp runner_test.cpp stats_test.cpp
    options_test.cpp vtest_test.cpp
  DEPS pomnet::edge_camera pomnet::rle opencv_imgproc opencv_imgcodecs opencv_videoio opencv_video)

# End to end: the real pomnet-edge-camera on `pomnet sim` video, received by a
# DDS subscriber in the test (loopback profile, a domain of its own).
pomnet_test(NAME edge_camera_process_test
  SOURCES process_test.cpp
  DEPS pomnet::edge_camera pomnet::dds pomnet::rle_cv opencv_imgcodecs)
target_compile_definitions(edge_camera_process_test PRIVATE
  EDGE_CAMERA_EXE="$<TARGET_FILE:pomnet-edge-camera>"
  POMNET_EXE="$<TARGET_FILE:pomnet>")
add_dependencies(edge_camera_process_test pomnet-edge-camera pomnet)
