# `pomnet doctor`: per room, the nodes, streams and rates seen on DDS.
add_library(pomnet_tool_doctor STATIC doctor_command.cpp)
target_link_libraries(pomnet_tool_doctor PUBLIC pomnet_tool_headers
  PRIVATE pomnet::dds pomnet::config pomnet_warnings)
