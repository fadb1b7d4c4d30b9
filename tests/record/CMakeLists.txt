# record/replay tests
pomnet_test(NAME mcap_test SOURCES mcap_test.cpp DEPS pomnet::mcap)
# replay's time specs, playback clock (manual clock), histogram; the option parser.
pomnet_test(NAME playback_test SOURCES playback_test.cpp DEPS pomnet_record_common)

# The real pomnet record/info executables over DDS.
pomnet_test(NAME record_dds_test SOURCES record_dds_test.cpp DEPS pomnet_record_common)
target_compile_definitions(record_dds_test PRIVATE POMNET_EXE="$<TARGET_FILE:pomnet>")
add_dependencies(record_dds_test pomnet)

# The independent reader: npm's @mcap/* and @foxglove/omgidl-* on our file.
add_test(NAME record_node_reader
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/node_reader_test.sh $<TARGET_FILE:record_dds_test>
    ${CMAKE_CURRENT_BINARY_DIR}/node_reader ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(record_node_reader PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)

# A live run (sim, four edge cameras, fusion server) recorded with --foxglove,
# solved offline from the MCAP; the Foxglove channels decoded with protobuf.
pomnet_test(NAME record_roundtrip_test SOURCES record_roundtrip_test.cpp DEPS pomnet_record_common protobuf::libprotobuf)
target_compile_definitions(record_roundtrip_test PRIVATE POMNET_EXE="$<TARGET_FILE:pomnet>"
  POMNET_FUSION_SERVER="$<TARGET_FILE:pomnet-fusion-server>" POMNET_EDGE_CAMERA="$<TARGET_FILE:pomnet-edge-camera>")
add_dependencies(record_roundtrip_test pomnet pomnet-fusion-server pomnet-edge-camera)

# libFuzzer target for the MCAP reader: files users bring from elsewhere
# (cmake/PomnetFuzz.cmake; seeds in corpus_mcap/: small files of each
# compression, one cut short, two real recordings).
pomnet_fuzz_test(NAME mcap_fuzz_read MAX_LEN 16384 CORPUS corpus_mcap
  SOURCES fuzz_mcap.cpp ${CMAKE_SOURCE_DIR}/common/mcap/src/mcap.cpp
  INCLUDES ${CMAKE_SOURCE_DIR}/common/mcap/include
  LIBS -lzstd -llz4
  DEPENDS ${CMAKE_SOURCE_DIR}/common/mcap/include/pomnet/mcap/mcap.hpp
    ${CMAKE_SOURCE_DIR}/common/core/include/pomnet/status.hpp)
