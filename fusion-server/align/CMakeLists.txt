# pomnet::align — frame-set alignment by capture time and the UWB tag window.
# Pure: no DDS, no logging; time is a parameter.
pomnet_library(NAME align SOURCES src/tag_window.cpp src/clock_watch.cpp PUBLIC_DEPS pomnet::core)
