# pomnet calibrate: intrinsics from chessboard images or a video, extrinsics
# from measured room points (and a check image). The room file is changed
# through pomnet_tool_room_edit, shared with pomnet import --calibration.
add_library(pomnet_tool_calibrate STATIC
  calibrate_command.cpp intrinsics_command.cpp extrinsics_command.cpp points_csv.cpp check_image.cpp)
target_link_libraries(pomnet_tool_calibrate PUBLIC pomnet_tool_headers
  PRIVATE pomnet_tool_room_edit pomnet::config pomnet::geometry
          opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio opencv_calib3d pomnet_warnings)
