# record bench: MCAP writer throughput and replay schedule accuracy.
add_executable(bench_record bench_record.cpp)
target_link_libraries(bench_record PRIVATE pomnet_record_common pomnet_warnings)
target_compile_definitions(bench_record PRIVATE POMNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  POMNET_EXE="$<TARGET_FILE:pomnet>")
add_dependencies(bench_record pomnet)
