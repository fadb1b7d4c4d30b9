# bench_edge_camera: whole-pipeline time per 640x480 frame and silhouette
# bytes per frame (run it under `taskset -c 1`).
add_executable(bench_edge_camera bench_edge_camera.cpp)
target_link_libraries(bench_edge_camera PRIVATE pomnet::edge_camera pomnet::config pomnet::geometry
  opencv_imgproc opencv_imgcodecs opencv_videoio pomnet_warnings)
target_compile_definitions(bench_edge_camera PRIVATE POMNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
