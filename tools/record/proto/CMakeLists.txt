# pomnet_foxglove_proto — the Foxglove schemas (foxglove/*.proto, the public
# Foxglove message definitions) compiled by protoc into the build tree;
# include them as "foxglove/Grid.pb.h". Generated here, with this folder as
# the import root, so that the file names in their descriptors are
# "foxglove/Grid.proto", as Foxglove's own.
add_library(pomnet_foxglove_proto STATIC)
set(_fox_out "${CMAKE_CURRENT_BINARY_DIR}/gen")
file(MAKE_DIRECTORY "${_fox_out}")
foreach(_p Color CylinderPrimitive Grid KeyValuePair PackedElementField Pose Quaternion RawImage SceneEntity
        SceneEntityDeletion SceneUpdate TextPrimitive Vector2 Vector3)
  target_sources(pomnet_foxglove_proto PRIVATE foxglove/${_p}.proto)
endforeach()
protobuf_generate(TARGET pomnet_foxglove_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR "${_fox_out}")
target_include_directories(pomnet_foxglove_proto PUBLIC $<BUILD_INTERFACE:${_fox_out}>)
target_link_libraries(pomnet_foxglove_proto PUBLIC protobuf::libprotobuf)
target_compile_options(pomnet_foxglove_proto PRIVATE -w)
