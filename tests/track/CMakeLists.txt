# Unit tests of pomnet::track on synthetic sequences (no sleeps, no files).
pomnet_test(NAME test_track
  SOURCES kalman_test.cpp tag_binder_test.cpp tracker_test.cpp ksp_test.cpp
  DEPS pomnet::track)
