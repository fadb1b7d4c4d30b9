# `pomnet pom`: a drop-in for the original POM program on a .pom file.
add_library(pomnet_tool_pom STATIC pom_command.cpp)
target_link_libraries(pomnet_tool_pom
  PUBLIC pomnet_tool_headers
  PRIVATE pomnet::pomfile pomnet::pom opencv_core opencv_imgcodecs pomnet_warnings)
