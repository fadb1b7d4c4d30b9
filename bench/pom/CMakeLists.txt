# bench_pom: naive against fast on the reference test and on a generated
# 640x480 four-camera room; prints ms per frame, iterations, ratio, peak RSS.
add_executable(bench_pom bench_pom.cpp)
target_link_libraries(bench_pom PRIVATE pomnet::pom pomnet::pomfile pomnet::geometry pomnet::config
  opencv_core opencv_imgcodecs pomnet_warnings)
target_compile_definitions(bench_pom PRIVATE
  POMNET_SHARED_DIR="${POMNET_SHARED_DIR}" POMNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
