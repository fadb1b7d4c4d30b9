# pomnet::config_proto — the room schema (proto/room.proto) compiled by protoc
# into the build tree; include it as "pomnet/config/room.pb.h". Generated code
# is never committed.
add_library(pomnet_config_proto STATIC)
add_library(pomnet::config_proto ALIAS pomnet_config_proto)
set(POMNET_CONFIG_PROTO_OUT "${CMAKE_CURRENT_BINARY_DIR}/gen")
file(MAKE_DIRECTORY "${POMNET_CONFIG_PROTO_OUT}/pomnet/config")
target_sources(pomnet_config_proto PRIVATE proto/room.proto)
protobuf_generate(TARGET pomnet_config_proto LANGUAGE cpp APPEND_PATH
  PROTOC_OUT_DIR "${POMNET_CONFIG_PROTO_OUT}/pomnet/config")
target_include_directories(pomnet_config_proto PUBLIC
  $<BUILD_INTERFACE:${POMNET_CONFIG_PROTO_OUT}>)
target_link_libraries(pomnet_config_proto PUBLIC protobuf::libprotobuf)
set_target_properties(pomnet_config_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)

# pomnet::config — load, validate and print room descriptions
# (pomnet/config/room.hpp). Validation uses the geometry to reject a camera
# whose view misses the grid, hence the (private) dependency on it.
pomnet_library(NAME config
  SOURCES src/room.cpp
  PUBLIC_DEPS pomnet::config_proto pomnet::core
  PRIVATE_DEPS pomnet::geometry opencv_imgcodecs)
