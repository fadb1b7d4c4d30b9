add_library(pomnet_tool_info STATIC info_command.cpp)
target_link_libraries(pomnet_tool_info PUBLIC pomnet_tool_headers PRIVATE pomnet::mcap pomnet_warnings)
