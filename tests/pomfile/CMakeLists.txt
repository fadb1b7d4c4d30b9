pomnet_test(NAME test_pomfile SOURCES pom_file_test.cpp DEPS pomnet::pomfile)
