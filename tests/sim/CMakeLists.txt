pomnet_test(NAME test_sim
  SOURCES scene_test.cpp uwb_sim_test.cpp render_test.cpp determinism_test.cpp pause_test.cpp
          lighting_test.cpp shadow_test.cpp
  DEPS pomnet::sim pomnet::geometry pomnet::config pomnet::metrics pomnet::edge_uwb opencv_imgcodecs)

# libFuzzer target for scenario files: the scenario proto in text, built into
# a scene against the paper room (cmake/PomnetFuzz.cmake; generated protobuf
# sources from the build tree).
set(POMNET_FUZZ_GEOMETRY_SOURCES
  ${CMAKE_SOURCE_DIR}/common/geometry/src/grid.cpp ${CMAKE_SOURCE_DIR}/common/geometry/src/camera_model.cpp
  ${CMAKE_SOURCE_DIR}/common/geometry/src/rectangles.cpp ${CMAKE_SOURCE_DIR}/common/geometry/src/view_mapper.cpp)
pomnet_fuzz_test(NAME sim_fuzz_scenario MAX_LEN 12288
  SOURCES fuzz_scenario.cpp ${CMAKE_SOURCE_DIR}/tools/sim/src/scenario.cpp
    ${CMAKE_SOURCE_DIR}/tools/sim/src/world.cpp ${CMAKE_SOURCE_DIR}/common/config/src/room.cpp
    ${CMAKE_BINARY_DIR}/common/config/gen/pomnet/config/room.pb.cc
    ${CMAKE_BINARY_DIR}/tools/sim/gen/pomnet/sim/scenario.pb.cc ${POMNET_FUZZ_GEOMETRY_SOURCES}
  INCLUDES ${CMAKE_SOURCE_DIR}/tools/sim/include ${CMAKE_SOURCE_DIR}/common/config/include
    ${CMAKE_SOURCE_DIR}/common/geometry/include ${CMAKE_BINARY_DIR}/common/config/gen
    ${CMAKE_BINARY_DIR}/tools/sim/gen ${EIGEN3_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS}
  LIBS $<TARGET_FILE:protobuf::libprotobuf> $<TARGET_FILE:opencv_calib3d> $<TARGET_FILE:opencv_imgcodecs>
    $<TARGET_FILE:opencv_imgproc> $<TARGET_FILE:opencv_core>
  TARGETS pomnet_config_proto pomnet_sim_proto
  DEPENDS ${CMAKE_SOURCE_DIR}/tools/sim/include/pomnet/sim/scene.hpp
    ${CMAKE_SOURCE_DIR}/tools/sim/include/pomnet/sim/world.hpp)
