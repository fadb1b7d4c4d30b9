pomnet_test(NAME test_fusion SOURCES room_fusion_test.cpp DEPS pomnet::fusion pomnet::rle)
