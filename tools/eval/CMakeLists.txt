# pomnet::metrics: the seed's localization metrics, CLEAR MODA/MODP, and the
# tracking metrics (CLEAR MOT, IDF1, tag-id accuracy), pure. Its Hungarian
# solver is pomnet::track's (one copy in the tree).
pomnet_library(NAME metrics
  SOURCES src/metrics.cpp src/tracking.cpp src/csv.cpp src/report.cpp
  PUBLIC_DEPS pomnet::core pomnet::track)

# `pomnet eval`
add_library(pomnet_tool_eval STATIC eval_command.cpp)
target_link_libraries(pomnet_tool_eval PUBLIC pomnet_tool_headers PRIVATE pomnet::metrics pomnet_warnings)
