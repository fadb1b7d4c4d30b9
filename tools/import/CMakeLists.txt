add_library(pomnet_tool_import STATIC import_command.cpp calibration_file.cpp)
target_link_libraries(pomnet_tool_import PUBLIC pomnet_tool_headers
  PRIVATE pomnet_tool_room_edit pomnet::config pomnet::geometry pomnet::pomfile opencv_core opencv_calib3d
          pomnet_warnings)
