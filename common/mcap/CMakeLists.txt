# pomnet::mcap: pure MCAP writer and reader (standard library, libzstd, liblz4).
find_package(PkgConfig REQUIRED)
pkg_check_modules(POMNET_ZSTD REQUIRED IMPORTED_TARGET GLOBAL libzstd)
pkg_check_modules(POMNET_LZ4 REQUIRED IMPORTED_TARGET GLOBAL liblz4)
pomnet_library(NAME mcap SOURCES src/mcap.cpp
  PUBLIC_DEPS pomnet::core
  PRIVATE_DEPS PkgConfig::POMNET_ZSTD PkgConfig::POMNET_LZ4)
