# Benchmark programs: each prints its own figures (see the issues for targets).
find_package(benchmark REQUIRED)
add_subdirectory(rle)
add_subdirectory(pom)
add_subdirectory(sim)
add_subdirectory(uwb)
add_subdirectory(eval)
add_subdirectory(edge_camera)
add_subdirectory(record)
