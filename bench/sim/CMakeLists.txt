# bench_sim: the simulator's speed on the paper scenario (4 cameras, 25 fps).
add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE pomnet::sim opencv_imgcodecs opencv_videoio pomnet_warnings)
target_compile_definitions(bench_sim PRIVATE POMNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
