# bench_uwb: readings/s the edge-uwb gateway forwards on one core and the
# latency it adds (packet arrival -> publish), printed. Target: 10,000/s.
add_executable(bench_uwb bench_uwb.cpp)
target_link_libraries(bench_uwb PRIVATE pomnet::edge_uwb_dds pomnet_warnings)
target_compile_definitions(bench_uwb PRIVATE POMNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
