# pomnet::geometry — cameras, the ground grid and POM rectangles. Pure: Eigen,
# OpenCV calib3d and the room schema's messages; no DDS, no logging.
pomnet_library(NAME geometry
  SOURCES src/grid.cpp src/camera_model.cpp src/rectangles.cpp src/view_mapper.cpp
  PUBLIC_DEPS pomnet::core pomnet::config_proto Eigen3::Eigen opencv_core
  PRIVATE_DEPS opencv_calib3d opencv_imgproc)
