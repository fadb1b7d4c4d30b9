# deployment tests: the deploy/ profiles, pomnet doctor, the install tree.
pomnet_test(NAME test_deploy_profiles SOURCES profiles_test.cpp DEPS pomnet::dds pomnet::idl)
target_compile_definitions(test_deploy_profiles PRIVATE POMNET_TOOL="$<TARGET_FILE:pomnet>")
add_dependencies(test_deploy_profiles pomnet)

pomnet_test(NAME test_deploy_doctor SOURCES doctor_test.cpp
  DEPS pomnet::dds pomnet::idl pomnet::config pomnet::geometry pomnet::rle)
target_compile_definitions(test_deploy_doctor PRIVATE
  POMNET_DEPLOY_TEST_DDS
  POMNET_TOOL="$<TARGET_FILE:pomnet>"
  POMNET_FUSION_SERVER="$<TARGET_FILE:pomnet-fusion-server>")
add_dependencies(test_deploy_doctor pomnet pomnet-fusion-server)

# Builds a Cyclone DDS C peer at test time (cc, idlc); skips when Cyclone
# cannot be installed.
pomnet_test(NAME test_deploy_cyclone SOURCES cyclone_test.cpp
  DEPS pomnet::dds pomnet::idl pomnet::config pomnet::geometry pomnet::rle)
target_compile_definitions(test_deploy_cyclone PRIVATE
  POMNET_DEPLOY_TEST_DDS
  POMNET_FUSION_SERVER="$<TARGET_FILE:pomnet-fusion-server>")
add_dependencies(test_deploy_cyclone pomnet-fusion-server)

# Stands in for a room's edge processes (silhouettes of every camera, tag 7).
add_executable(deploy_room_publisher room_publisher.cpp)
target_link_libraries(deploy_room_publisher PRIVATE pomnet::dds pomnet::idl pomnet::config pomnet::geometry
  pomnet::rle pomnet::edge_uwb_parse pomnet::options pomnet_warnings)

# The Detections sink of the multi-host test (one line per sample, arrival time).
add_executable(deploy_detections_sink detections_sink.cpp)
target_link_libraries(deploy_detections_sink PRIVATE pomnet::dds pomnet::idl pomnet::options pomnet_warnings)

# Network namespaces as hosts (needs root; skips otherwise).
pomnet_test(NAME test_deploy_netns SOURCES netns_test.cpp DEPS pomnet::core)
target_compile_definitions(test_deploy_netns PRIVATE
  POMNET_TOOL="$<TARGET_FILE:pomnet>"
  POMNET_FUSION_SERVER="$<TARGET_FILE:pomnet-fusion-server>"
  POMNET_EDGE_UWB="$<TARGET_FILE:pomnet-edge-uwb>"
  POMNET_ROOM_PUBLISHER="$<TARGET_FILE:deploy_room_publisher>"
  POMNET_DETECTIONS_SINK="$<TARGET_FILE:deploy_detections_sink>")
add_dependencies(test_deploy_netns pomnet pomnet-fusion-server pomnet-edge-uwb deploy_room_publisher
  deploy_detections_sink)

# `cmake --install` into a temporary prefix: everything there, units valid.
add_test(NAME DeployInstall.InstallTreeAndUnits
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/install-check
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_install.cmake)

# Two rooms, one domain: partitions keep them apart; a room added later.
pomnet_test(NAME test_deploy_isolation SOURCES isolation_test.cpp DEPS pomnet::dds pomnet::idl)
target_compile_definitions(test_deploy_isolation PRIVATE
  POMNET_DEPLOY_TEST_DDS
  POMNET_TOOL="$<TARGET_FILE:pomnet>"
  POMNET_FUSION_SERVER="$<TARGET_FILE:pomnet-fusion-server>"
  POMNET_ROOM_PUBLISHER="$<TARGET_FILE:deploy_room_publisher>")
add_dependencies(test_deploy_isolation pomnet pomnet-fusion-server deploy_room_publisher)

# A primary and a standby fusion server on one room: exclusive ownership, take-over after kill -9.
pomnet_test(NAME test_deploy_standby SOURCES standby_test.cpp DEPS pomnet::dds pomnet::idl)
target_compile_definitions(test_deploy_standby PRIVATE
  POMNET_DEPLOY_TEST_DDS
  POMNET_TOOL="$<TARGET_FILE:pomnet>"
  POMNET_FUSION_SERVER="$<TARGET_FILE:pomnet-fusion-server>"
  POMNET_ROOM_PUBLISHER="$<TARGET_FILE:deploy_room_publisher>")
add_dependencies(test_deploy_standby pomnet pomnet-fusion-server deploy_room_publisher)

# The discovery-server unit's KillSignal ends fast-discovery-server cleanly
# (exit 0, no shared-memory segments left). Port 12811: only this test uses it.
add_test(NAME DeployInstall.DiscoveryServerUnitStopsCleanly
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/discovery_server_stop.sh
          ${CMAKE_SOURCE_DIR}/deploy/systemd/pomnet-discovery-server@.service.in 12811)
set_tests_properties(DeployInstall.DiscoveryServerUnitStopsCleanly PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)

# A camera box with a skewed clock (faketime): doctor's offset, the server's
# clock watch, and --clock-correction estimate against an unskewed run.
pomnet_test(NAME test_deploy_clock_skew SOURCES clock_skew_test.cpp DEPS pomnet::dds pomnet::idl)
target_compile_definitions(test_deploy_clock_skew PRIVATE
  POMNET_DEPLOY_TEST_DDS
  POMNET_TOOL="$<TARGET_FILE:pomnet>"
  POMNET_FUSION_SERVER="$<TARGET_FILE:pomnet-fusion-server>"
  POMNET_ROOM_PUBLISHER="$<TARGET_FILE:deploy_room_publisher>")
add_dependencies(test_deploy_clock_skew pomnet pomnet-fusion-server deploy_room_publisher)
