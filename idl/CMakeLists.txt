# Every topic type, one self-contained IDL file each (no #include), so that a
# recording can store each file as its type's omgidl schema.
set(POMNET_IDL_FILES
  ${CMAKE_CURRENT_SOURCE_DIR}/Silhouette.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/UwbReading.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/OccupancyMap.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/Detections.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/Tracks.idl
  ${CMAKE_CURRENT_SOURCE_DIR}/NodeStatus.idl
  CACHE INTERNAL "pomnet IDL files")
pomnet_idl_generate(TARGET pomnet_idl FILES ${POMNET_IDL_FILES})
add_library(pomnet::idl ALIAS pomnet_idl)
