# edge-camera: the pure core (sources, pipeline, loop, stats, options).
pomnet_test(NAME edge_camera_test
  SOURCES source_test.cpp pipeline_test.cpp runner_test.cpp stats_test.cpp options_test.cpp
  DEPS pomnet::edge_camera pomnet::rle opencv_imgproc opencv_imgcodecs opencv_videoio)
