# record/replay tests
pomnet_test(NAME mcap_test SOURCES mcap_test.cpp DEPS pomnet::mcap)
