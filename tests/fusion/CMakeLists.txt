pomnet_test(NAME test_fusion SOURCES room_fusion_test.cpp DEPS pomnet::fusion pomnet::rle)

pomnet_test(NAME test_fusion_server SOURCES fusion_server_test.cpp
  DEPS pomnet::dds pomnet::idl pomnet::config pomnet::geometry pomnet::rle)
target_compile_definitions(test_fusion_server PRIVATE
  POMNET_FUSION_SERVER="$<TARGET_FILE:pomnet-fusion-server>")
add_dependencies(test_fusion_server pomnet-fusion-server)

pomnet_test(NAME test_fusion_live SOURCES fusion_live_test.cpp DEPS pomnet::dds pomnet::idl)
target_compile_definitions(test_fusion_live PRIVATE
  POMNET_EXE="$<TARGET_FILE:pomnet>"
  POMNET_FUSION_SERVER="$<TARGET_FILE:pomnet-fusion-server>"
  POMNET_EDGE_CAMERA="$<TARGET_FILE:pomnet-edge-camera>")
add_dependencies(test_fusion_live pomnet pomnet-fusion-server pomnet-edge-camera)

# Rooms as users calibrate them (rvec poses, two camera models, distortion,
# floor regions, raw-image masks offline), loaded from real files.
pomnet_test(NAME test_real_room SOURCES real_room_test.cpp
  DEPS pomnet::fusion pomnet::fusion_offline pomnet::rle opencv_imgcodecs opencv_imgproc opencv_calib3d)

# The fusion server's process in one process (options, configure, run on a
# loopback domain, stop) and convert.cpp.
pomnet_test(NAME test_fusion_app SOURCES fusion_app_test.cpp
  DEPS pomnet::fusion_app pomnet::fusion_server pomnet::dds pomnet::idl pomnet::config pomnet::geometry pomnet::rle)
