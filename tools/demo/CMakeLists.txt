add_library(pomnet_tool_demo STATIC demo_command.cpp)
target_link_libraries(pomnet_tool_demo PUBLIC pomnet_tool_headers PRIVATE pomnet::dds pomnet_warnings)
