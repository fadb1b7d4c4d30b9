# pomnet::fusion_app — the pomnet-fusion-server process (options, configure,
# run online over DDS or offline on files, stop), so that tests can run it in
# one process; fusion-server/main.cpp is its thin main.
pomnet_library(NAME fusion_app SOURCES src/app_options.cpp src/app.cpp
  PUBLIC_DEPS pomnet::fusion_server pomnet::fusion pomnet::dds pomnet::options pomnet::config spdlog::spdlog
  PRIVATE_DEPS pomnet::fusion_offline)
