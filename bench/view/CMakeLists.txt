# bench_view: pomnet view's added latency DDS -> WebSocket client and its CPU
# for 1 and 8 rooms (issue 21), with a real pomnet view process.
add_executable(bench_view bench_view.cpp)
target_link_libraries(bench_view PRIVATE pomnet_view pomnet_view_ws_client pomnet::dds pomnet::idl pomnet::config
  pomnet::geometry pomnet::rle pomnet::core pomnet_warnings)
target_compile_definitions(bench_view PRIVATE POMNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}" POMNET_EXE="$<TARGET_FILE:pomnet>")
add_dependencies(bench_view pomnet)
