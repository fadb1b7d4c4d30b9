# pomnet::track — people followed over time: the online tracker (Kalman +
# Hungarian + tag binding), the offline k-shortest-paths solution on occupancy
# maps, and the Hungarian solver that pomnet::metrics shares. Pure: the
# standard library and Eigen only (pomnet::core for Status/Result).
pomnet_library(NAME track
  SOURCES src/hungarian.cpp src/kalman.cpp src/tag_binder.cpp src/tracker.cpp src/ksp.cpp
  PUBLIC_DEPS pomnet::core Eigen3::Eigen)
