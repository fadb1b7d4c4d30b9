# pomnet view (issue 21): the rooms live over the Foxglove WebSocket protocol
# and as a static web page (web/), from one port.
#   pomnet_view_ws         the sockets: websocketpp over standalone asio (C++17:
#                          websocketpp 0.8 does not compile as C++20)
#   pomnet_view_ws_client  a Foxglove WebSocket client for tests and the bench
#   pomnet_view            protocol, client queues, camera states, the bridge,
#                          JSON, web files, options (no sockets, no DDS participant)
#   pomnet_tool_view       `pomnet view` itself (DDS readers, status heartbeat)

find_path(POMNET_WEBSOCKETPP_INCLUDE websocketpp/server.hpp REQUIRED)  # libwebsocketpp-dev
find_path(POMNET_ASIO_INCLUDE asio.hpp REQUIRED)                       # libasio-dev

add_library(pomnet_view_ws STATIC ws_server.cpp)
add_library(pomnet_view_ws_client STATIC ws_client.cpp)
foreach(_t pomnet_view_ws pomnet_view_ws_client)
  set_target_properties(${_t} PROPERTIES CXX_STANDARD 17)
  target_include_directories(${_t} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_include_directories(${_t} SYSTEM PRIVATE ${POMNET_WEBSOCKETPP_INCLUDE} ${POMNET_ASIO_INCLUDE})
  target_compile_definitions(${_t} PRIVATE ASIO_STANDALONE)
  target_link_libraries(${_t} PUBLIC Threads::Threads PRIVATE pomnet_warnings)
endforeach()

add_library(pomnet_view STATIC protocol.cpp client_queue.cpp camera_state.cpp view_json.cpp bridge.cpp
  web_files.cpp view_options.cpp)
target_include_directories(pomnet_view PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(pomnet_view PRIVATE POMNET_VIEW_WEB_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/web")
target_link_libraries(pomnet_view
  PUBLIC pomnet::idl pomnet::config pomnet::core pomnet::status_registry pomnet_view_ws pomnet::dds
  PRIVATE pomnet_record_common pomnet_record_foxglove pomnet::geometry protobuf::libprotobuf pomnet_warnings)

add_library(pomnet_tool_view STATIC view_command.cpp)
target_link_libraries(pomnet_tool_view PUBLIC pomnet_tool_headers
  PRIVATE pomnet_view pomnet_record_common pomnet::dds pomnet_warnings)

# The page: no build step; installed next to the binaries' share/, found there
# (or in this source tree) at run time.
install(DIRECTORY web/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pomnet/web)
