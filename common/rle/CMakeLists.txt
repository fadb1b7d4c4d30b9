# pomnet::rle — run-length codec for binary silhouette masks (pure: standard
# library + pomnet::core, so the fuzzer builds with clang alone).
# pomnet::rle_cv — the thin cv::Mat adapter.
pomnet_library(NAME rle SOURCES src/rle.cpp PUBLIC_DEPS pomnet::core)
pomnet_library(NAME rle_cv SOURCES src/rle_cv.cpp PUBLIC_DEPS pomnet::rle opencv_core)
