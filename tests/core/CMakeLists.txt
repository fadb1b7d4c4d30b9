pomnet_test(NAME test_core SOURCES clock_test.cpp status_test.cpp DEPS pomnet::core)
