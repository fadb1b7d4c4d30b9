pomnet_test(NAME test_align SOURCES frame_aligner_test.cpp tag_window_test.cpp clock_watch_test.cpp DEPS pomnet::align)
