# pomnet_tool_room_edit: changing one camera's calibration in a room file
# (read the file as written, find the camera, validate, back up, write back),
# shared by `pomnet calibrate` and `pomnet import --calibration`.
add_library(pomnet_tool_room_edit STATIC room_edit.cpp)
target_include_directories(pomnet_tool_room_edit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(pomnet_tool_room_edit PUBLIC pomnet::config opencv_core PRIVATE pomnet_warnings)
