# pomnet record, and what replay and info share with it (pomnet_record_common):
# the IDL text of each type as its MCAP schema, CDR (de)serialization with the
# generated PubSubTypes, the topic table, and the pure
# playback parts (time specs, playback clock, lateness histogram).

# Each IDL file's text, embedded at build time (reconfigures when one changes).
set(_idl_inc ${CMAKE_CURRENT_BINARY_DIR}/generated/pomnet/record/idl_schemas.inc)
set(_idl_content "// Generated from idl/*.idl by tools/record/CMakeLists.txt; do not edit.\n")
foreach(_idl IN LISTS POMNET_IDL_FILES)
  get_filename_component(_type ${_idl} NAME_WE)
  file(READ ${_idl} _text)
  string(APPEND _idl_content "POMNET_IDL_SCHEMA(\"pomnet::${_type}\", R\"pomnetidl(${_text})pomnetidl\")\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_idl})
endforeach()
file(WRITE ${_idl_inc}.tmp "${_idl_content}")
configure_file(${_idl_inc}.tmp ${_idl_inc} COPYONLY)

add_library(pomnet_record_common STATIC record_common.cpp playback.cpp)
target_include_directories(pomnet_record_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(pomnet_record_common PUBLIC pomnet::dds pomnet::mcap PRIVATE pomnet_warnings)

# The Foxglove schemas (proto/foxglove/*.proto): pomnet_foxglove_proto.
add_subdirectory(proto)

# OccupancyMap / Detections / Tracks / Silhouette -> foxglove.Grid /
# foxglove.SceneUpdate / foxglove.RawImage; shared by record --foxglove and
# pomnet view (tools/view).
add_library(pomnet_record_foxglove STATIC foxglove.cpp)
target_include_directories(pomnet_record_foxglove PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(pomnet_record_foxglove PUBLIC pomnet::idl PRIVATE pomnet_foxglove_proto pomnet::rle
  pomnet_warnings)

add_library(pomnet_tool_record STATIC record_command.cpp)
target_link_libraries(pomnet_tool_record PUBLIC pomnet_tool_headers
  PRIVATE pomnet_record_common pomnet_record_foxglove pomnet_warnings)
