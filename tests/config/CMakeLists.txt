pomnet_test(NAME test_config
  SOURCES test_room.cpp test_paper_room.cpp
  DEPS pomnet::config pomnet::geometry)
