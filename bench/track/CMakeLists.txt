# bench_track: CPU per Tracker::update for 10 and 30 simulated people (median,
# p99 µs; target <= 1 ms per set for 10), with the run's MOT/ID/tag scores.
add_executable(bench_track bench_track.cpp)
target_link_libraries(bench_track PRIVATE pomnet::track pomnet::metrics pomnet_warnings)
