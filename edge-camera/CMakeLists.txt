# The people-detector front ends (detector.cpp) need two more OpenCV modules,
# linked into this library only (its headers need neither).
find_package(OpenCV 4 REQUIRED COMPONENTS objdetect dnn)

# pomnet::edge_camera — the pure core of an edge camera: sources, the
# silhouette pipeline (background model, people detectors), the frame loop,
# statistics, debug output, options. No DDS, no logging.
pomnet_library(NAME edge_camera
  SOURCES
    src/source.cpp
    src/frame_time.cpp
    src/pipeline_options.cpp
    src/background.cpp
    src/detector.cpp
    src/pipeline.cpp
    src/stats.cpp
    src/runner.cpp
    src/debug_writer.cpp
    src/options.cpp
  PUBLIC_DEPS pomnet::core pomnet::geometry opencv_core opencv_video
  PRIVATE_DEPS pomnet::rle pomnet::dds_options pomnet::options opencv_imgproc opencv_imgcodecs opencv_videoio opencv_calib3d
    opencv_objdetect opencv_dnn)

# pomnet::edge_camera_dds — the DDS adapter (silhouette writer, status bridge)
# and the process itself (run_app).
pomnet_library(NAME edge_camera_dds
  SOURCES src/dds_sink.cpp src/app.cpp
  PUBLIC_DEPS pomnet::edge_camera pomnet::dds pomnet::status_registry
  PRIVATE_DEPS pomnet::config spdlog::spdlog)

add_executable(pomnet-edge-camera main.cpp)
target_link_libraries(pomnet-edge-camera PRIVATE pomnet::edge_camera_dds pomnet_warnings)
install(TARGETS pomnet-edge-camera RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
