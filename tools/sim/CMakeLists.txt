# pomnet::sim_proto — the scenario schema (proto/scenario.proto), generated in
# the build tree; include it as "pomnet/sim/scenario.pb.h".
add_library(pomnet_sim_proto STATIC)
add_library(pomnet::sim_proto ALIAS pomnet_sim_proto)
set(POMNET_SIM_PROTO_OUT "${CMAKE_CURRENT_BINARY_DIR}/gen")
file(MAKE_DIRECTORY "${POMNET_SIM_PROTO_OUT}/pomnet/sim")
target_sources(pomnet_sim_proto PRIVATE proto/scenario.proto)
protobuf_generate(TARGET pomnet_sim_proto LANGUAGE cpp APPEND_PATH
  PROTOC_OUT_DIR "${POMNET_SIM_PROTO_OUT}/pomnet/sim")
target_include_directories(pomnet_sim_proto PUBLIC $<BUILD_INTERFACE:${POMNET_SIM_PROTO_OUT}>)
target_link_libraries(pomnet_sim_proto PUBLIC protobuf::libprotobuf)

# pomnet::sim — the simulated room: people, furniture, camera rendering,
# silhouette masks, UWB readings, ground truth.
pomnet_library(NAME sim
  SOURCES src/rng.cpp src/scenario.cpp src/world.cpp src/lighting.cpp src/shadows.cpp src/render.cpp
          src/uwb_sim.cpp src/simulator.cpp
  PUBLIC_DEPS pomnet::core pomnet::geometry pomnet::config pomnet::sim_proto pomnet::metrics
              opencv_core opencv_imgproc
  PRIVATE_DEPS opencv_imgcodecs opencv_videoio opencv_calib3d)

# `pomnet sim`
add_library(pomnet_tool_sim STATIC sim_command.cpp)
target_link_libraries(pomnet_tool_sim PUBLIC pomnet_tool_headers PRIVATE pomnet::sim pomnet_warnings)
