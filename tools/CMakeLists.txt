add_library(pomnet_tool_headers INTERFACE)
target_include_directories(pomnet_tool_headers INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Every subcommand parses its options with pomnet::options.
target_link_libraries(pomnet_tool_headers INTERFACE pomnet::options)

# Shared by calibrate and import: changing a camera block of a room file.
add_subdirectory(room_edit)

# One library per subcommand, listed in include/pomnet/tools/command_list.inc.
set(POMNET_COMMANDS demo pom import calibrate sim eval record replay info doctor view)
foreach(cmd IN LISTS POMNET_COMMANDS)
  add_subdirectory(${cmd})
endforeach()

add_executable(pomnet main.cpp)
foreach(cmd IN LISTS POMNET_COMMANDS)
  target_link_libraries(pomnet PRIVATE pomnet_tool_${cmd})
endforeach()
target_link_libraries(pomnet PRIVATE pomnet_tool_headers pomnet::options pomnet_warnings)
install(TARGETS pomnet RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# `pomnet demo` starts these; building pomnet builds them.
add_dependencies(pomnet pomnet-fusion-server pomnet-edge-camera pomnet-edge-uwb)
