# The command-line layer every executable uses (pomnet::options).
pomnet_test(NAME test_options SOURCES options_test.cpp DEPS pomnet::options)
