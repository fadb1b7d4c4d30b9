# pomnet::pom — the POM solver (naive and fast), the UWB term and detections.
# Pure: standard library only. The AVX-512 kernels carry a target attribute
# and are chosen at run time, so the default build stays portable.
pomnet_library(NAME pom
  SOURCES src/solver.cpp src/kernels_scalar.cpp src/kernels_avx512.cpp src/uwb_term.cpp
    src/detections.cpp
  PUBLIC_DEPS pomnet::core
  PRIVATE_DEPS Threads::Threads)
target_link_libraries(pomnet_pom PUBLIC Threads::Threads)
# The solver's hot loops gain ~3 % at -O3 over the build type's -O2
# (bench_pom, 320x240, alternating runs).
set_source_files_properties(src/solver.cpp src/kernels_avx512.cpp PROPERTIES COMPILE_OPTIONS "-O3")
