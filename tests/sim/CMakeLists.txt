pomnet_test(NAME test_sim
  SOURCES scene_test.cpp uwb_sim_test.cpp render_test.cpp determinism_test.cpp pause_test.cpp
          lighting_test.cpp shadow_test.cpp
  DEPS pomnet::sim pomnet::geometry pomnet::config pomnet::metrics pomnet::edge_uwb opencv_imgcodecs)
