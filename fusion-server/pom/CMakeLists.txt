# pomnet::pom — the POM solver (naive and fast), the UWB term and detections.
# Pure: standard library, and Google Highway's headers (not libhwy.so, whose
# start-up costs every process ~60 ms). The vector kernels are one source
# (src/kernels_simd.cpp) that Highway compiles for each target of the
# architecture (AVX2; NEON, SVE), chosen at run time with the hand-written
# AVX-512 ones (src/kernels_avx512.cpp), so the default build stays portable.
find_package(hwy REQUIRED)
pomnet_library(NAME pom
  SOURCES src/solver.cpp src/kernels_scalar.cpp src/kernels_simd.cpp src/kernels_avx512.cpp src/uwb_term.cpp
    src/detections.cpp
  PUBLIC_DEPS pomnet::core
  PRIVATE_DEPS Threads::Threads)
target_include_directories(pomnet_pom PRIVATE $<TARGET_PROPERTY:hwy::hwy,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(pomnet_pom PUBLIC Threads::Threads)
# kernels_simd.cpp includes itself once per target (HWY_TARGET_INCLUDE).
target_include_directories(pomnet_pom PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# The solver's hot loops gain ~3 % at -O3 over the build type's -O2
# (bench_pom, 320x240, alternating runs).
set_source_files_properties(src/solver.cpp src/kernels_simd.cpp src/kernels_avx512.cpp PROPERTIES COMPILE_OPTIONS "-O3")
