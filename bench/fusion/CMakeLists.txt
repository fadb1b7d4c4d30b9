add_executable(bench_fusion bench_fusion.cpp)
target_link_libraries(bench_fusion PRIVATE pomnet::fusion_server pomnet::rle pomnet_warnings)
target_compile_definitions(bench_fusion PRIVATE POMNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
