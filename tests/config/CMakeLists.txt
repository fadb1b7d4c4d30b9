pomnet_test(NAME test_config
  SOURCES test_room.cpp test_paper_room.cpp
  DEPS pomnet::config pomnet::geometry)

# libFuzzer target for room files: protobuf text + validation, with the
# generated room.pb.cc from the build tree and the geometry it validates with
# (cmake/PomnetFuzz.cmake).
set(POMNET_FUZZ_GEOMETRY_SOURCES
  ${CMAKE_SOURCE_DIR}/common/geometry/src/grid.cpp ${CMAKE_SOURCE_DIR}/common/geometry/src/camera_model.cpp
  ${CMAKE_SOURCE_DIR}/common/geometry/src/rectangles.cpp ${CMAKE_SOURCE_DIR}/common/geometry/src/view_mapper.cpp)
pomnet_fuzz_test(NAME config_fuzz_room MAX_LEN 8192
  SOURCES fuzz_room.cpp ${CMAKE_SOURCE_DIR}/common/config/src/room.cpp
    ${CMAKE_BINARY_DIR}/common/config/gen/pomnet/config/room.pb.cc ${POMNET_FUZZ_GEOMETRY_SOURCES}
  INCLUDES ${CMAKE_SOURCE_DIR}/common/config/include ${CMAKE_SOURCE_DIR}/common/geometry/include
    ${CMAKE_BINARY_DIR}/common/config/gen ${EIGEN3_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS}
  LIBS $<TARGET_FILE:protobuf::libprotobuf> $<TARGET_FILE:opencv_calib3d> $<TARGET_FILE:opencv_imgcodecs>
    $<TARGET_FILE:opencv_imgproc> $<TARGET_FILE:opencv_core>
  TARGETS pomnet_config_proto
  DEPENDS ${CMAKE_SOURCE_DIR}/common/config/include/pomnet/config/room.hpp)
