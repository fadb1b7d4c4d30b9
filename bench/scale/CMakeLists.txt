# bench_scale: 16 rooms x 4 cameras across two real fusion server processes (issue 9).
add_executable(bench_scale bench_scale.cpp)
target_link_libraries(bench_scale PRIVATE pomnet::dds pomnet::idl pomnet::config pomnet::geometry pomnet::rle
  pomnet::core pomnet_warnings)
target_compile_definitions(bench_scale PRIVATE POMNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  POMNET_FUSION_SERVER="$<TARGET_FILE:pomnet-fusion-server>")
add_dependencies(bench_scale pomnet-fusion-server)
