# `pomnet demo` (room_demo.cpp): the whole simulated room over DDS;
# `pomnet dds-check` (demo_command.cpp): every topic type between two
# participants, a quick check that DDS works on a host.
add_library(pomnet_tool_demo STATIC demo_command.cpp room_demo.cpp)
target_link_libraries(pomnet_tool_demo PUBLIC pomnet_tool_headers
  PRIVATE pomnet::dds pomnet::config pomnet::metrics pomnet::sim pomnet_warnings)
target_compile_definitions(pomnet_tool_demo PRIVATE
  POMNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  POMNET_FUSION_SERVER_EXE="$<TARGET_FILE:pomnet-fusion-server>"
  POMNET_EDGE_CAMERA_EXE="$<TARGET_FILE:pomnet-edge-camera>"
  POMNET_EDGE_UWB_EXE="$<TARGET_FILE:pomnet-edge-uwb>")
