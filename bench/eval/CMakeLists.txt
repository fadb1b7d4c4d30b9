# bench_eval: scores 9,000 simulated frames (3 people) from CSV files, prints the time.
add_executable(bench_eval bench_eval.cpp)
target_link_libraries(bench_eval PRIVATE pomnet::metrics pomnet_warnings)
