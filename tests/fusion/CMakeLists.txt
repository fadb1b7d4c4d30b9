pomnet_test(NAME test_fusion SOURCES room_fusion_test.cpp DEPS pomnet::fusion pomnet::rle)

pomnet_test(NAME test_fusion_server SOURCES fusion_server_test.cpp
  DEPS pomnet::dds pomnet::idl pomnet::config pomnet::geometry pomnet::rle)
target_compile_definitions(test_fusion_server PRIVATE
  POMNET_FUSION_SERVER="$<TARGET_FILE:pomnet-fusion-server>")
add_dependencies(test_fusion_server pomnet-fusion-server)
