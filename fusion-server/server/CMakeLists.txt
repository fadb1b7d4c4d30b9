# pomnet::fusion_server — the DDS adapter around pomnet::fusion.
pomnet_library(NAME fusion_server SOURCES src/convert.cpp src/server.cpp
  PUBLIC_DEPS pomnet::fusion pomnet::dds pomnet::idl)
