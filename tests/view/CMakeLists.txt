# pomnet view (issue 21).
# Without DDS: protocol, client queue, camera states, bridge, page files,
# options; the real WebSocket server and client in one process.
pomnet_test(NAME view_unit_test SOURCES view_unit_test.cpp
  DEPS pomnet_view pomnet_view_ws_client pomnet_record_foxglove pomnet_record_common pomnet_foxglove_proto
       pomnet::rle protobuf::libprotobuf)

# Live runs: pomnet-fusion-server + deploy_room_publisher + pomnet view; the
# Foxglove client and browser tests install npm packages into node/ of this
# build folder (npm_setup.sh) and report SKIPPED when they cannot.
add_executable(view_live_test view_live_test.cpp)
target_link_libraries(view_live_test PRIVATE pomnet_view pomnet_view_ws_client pomnet::dds pomnet::idl pomnet::core
  protobuf::libprotobuf GTest::gtest GTest::gtest_main pomnet_warnings)
target_compile_definitions(view_live_test PRIVATE
  POMNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}" POMNET_BINARY_DIR="${CMAKE_BINARY_DIR}"
  POMNET_DEPLOY_TEST_DDS
  POMNET_TOOL="$<TARGET_FILE:pomnet>"
  POMNET_FUSION_SERVER="$<TARGET_FILE:pomnet-fusion-server>"
  POMNET_ROOM_PUBLISHER="$<TARGET_FILE:deploy_room_publisher>")
add_dependencies(view_live_test pomnet pomnet-fusion-server deploy_room_publisher)
gtest_discover_tests(view_live_test DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 300 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
