# bench_rle: pomnet RLE vs PNG vs raw bit-packed masks (a plain program that
# prints a table and whether the issue's targets are met).
add_executable(bench_rle bench_rle.cpp)
target_link_libraries(bench_rle PRIVATE pomnet::rle opencv_core opencv_imgproc opencv_imgcodecs
  pomnet_warnings)
target_compile_definitions(bench_rle PRIVATE POMNET_SHARED_DIR="${POMNET_SHARED_DIR}")
