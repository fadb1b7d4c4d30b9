add_subdirectory(pom)
add_subdirectory(align)
add_subdirectory(track)
add_subdirectory(core)
add_subdirectory(server)

add_executable(pomnet-fusion-server src/main.cpp)
target_link_libraries(pomnet-fusion-server PRIVATE pomnet::fusion_server pomnet::fusion_offline pomnet_warnings)
install(TARGETS pomnet-fusion-server RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
