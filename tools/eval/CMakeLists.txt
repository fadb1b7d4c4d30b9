# pomnet::metrics: the seed's localization metrics and CLEAR MODA/MODP, pure.
pomnet_library(NAME metrics
  SOURCES src/hungarian.cpp src/metrics.cpp src/csv.cpp src/report.cpp
  PUBLIC_DEPS pomnet::core)

# `pomnet eval`
add_library(pomnet_tool_eval STATIC eval_command.cpp)
target_link_libraries(pomnet_tool_eval PUBLIC pomnet_tool_headers PRIVATE pomnet::metrics pomnet_warnings)
