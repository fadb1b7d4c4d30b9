# pomnet::fusion — one room's fusion (decode, align, UWB term, POM,
# detections, tag association) without DDS.
pomnet_library(NAME fusion SOURCES src/room_fusion.cpp
  PUBLIC_DEPS pomnet::align pomnet::config pomnet::geometry pomnet::pom pomnet::status_registry pomnet::track
  PRIVATE_DEPS pomnet::rle opencv_imgcodecs)

# pomnet::fusion_offline — the fusion on files (masks, frame times, UWB log),
# or on an MCAP recording (offline_mcap.cpp: CDR silhouettes and UWB readings
# decoded with the generated types and fusion_server's from_idl).
pomnet_library(NAME fusion_offline SOURCES src/offline.cpp src/offline_mcap.cpp
  PUBLIC_DEPS pomnet::fusion
  PRIVATE_DEPS pomnet::rle pomnet::metrics pomnet::edge_uwb opencv_imgcodecs pomnet::mcap pomnet::fusion_server)

