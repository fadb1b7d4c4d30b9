# pomnet::fusion — one room's fusion (decode, align, UWB term, POM,
# detections, tag association) without DDS.
pomnet_library(NAME fusion SOURCES src/room_fusion.cpp
  PUBLIC_DEPS pomnet::align pomnet::config pomnet::geometry pomnet::pom pomnet::status_registry
  PRIVATE_DEPS pomnet::rle)

# pomnet::fusion_offline — the fusion on files (masks, frame times, UWB log).
pomnet_library(NAME fusion_offline SOURCES src/offline.cpp
  PUBLIC_DEPS pomnet::fusion
  PRIVATE_DEPS pomnet::rle pomnet::metrics pomnet::edge_uwb opencv_imgcodecs)
