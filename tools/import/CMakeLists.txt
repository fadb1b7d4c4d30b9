add_library(pomnet_tool_import STATIC import_command.cpp)
target_link_libraries(pomnet_tool_import PUBLIC pomnet_tool_headers
  PRIVATE pomnet::config pomnet::geometry pomnet::pomfile pomnet_warnings)
