pomnet_test(NAME test_geometry
  SOURCES test_grid.cpp test_camera_model.cpp test_rectangles.cpp
  DEPS pomnet::geometry pomnet::config opencv_calib3d)
