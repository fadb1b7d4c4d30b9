// deploy_detections_sink: the Detections sink of the multi-host test, run in
// a namespace of its own. Prints one line per Detections sample of a room as
// it arrives, and exits after S seconds (or on SIGTERM):
//   det <arrival UTC ns> <set_number> <set_time_ns> <cameras used, comma-separated or ->
//   deploy_detections_sink --room ID --seconds S [DDS options]
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>

#include "Detections.h"
#include "pomnet/clock.hpp"
#include "pomnet/dds/endpoint.hpp"
#include "pomnet/dds/participant.hpp"
#include "pomnet/dds/partition.hpp"
#include "pomnet/dds/shutdown.hpp"
#include "pomnet/dds/participant_options.hpp"
#include "pomnet/options/options.hpp"

namespace pomnet {
namespace {

int run(int argc, char** argv) {
  std::string room;
  double seconds = 10;
  dds::ParticipantOptions dds_options;
  dds_options.name = "deploy-detections-sink";
  {
    CLI::App app{"Prints one line per Detections sample of a room as it arrives.", "deploy_detections_sink"};
    options::setup(app, "--room ID [options]");
    app.add_option("--room", room, "the room")->option_text("ID")->required();
    options::add_seconds(app, "--seconds", seconds, "how long to listen", 1e-9, 1e9);
    dds::add_participant_options(app, dds_options);
    if (const auto code = options::parse(app, argc, argv)) return *code;
  }
  try {
    dds::Participant participant(dds_options);
    dds::Reader<pomnet::Detections> reader(
        participant, {.partitions = {dds::partition_for_room(room)}, .qos = {}}, [](const pomnet::Detections& d) {
          std::string cams;
          for (const auto& c : d.cameras_used()) cams += (cams.empty() ? "" : ",") + c;
          std::printf("det %lld %llu %lld %s\n", static_cast<long long>(SystemClock::instance().now_ns()),
                      static_cast<unsigned long long>(d.set_number()), static_cast<long long>(d.set_time_ns()),
                      cams.empty() ? "-" : cams.c_str());
          std::fflush(stdout);
        });
    auto& stop = dds::ShutdownSignal::install();
    stop.wait_for(std::chrono::milliseconds(static_cast<long>(seconds * 1000)));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "deploy_detections_sink: DDS: %s\n", e.what());
    return 3;
  }
  return 0;
}

}  // namespace
}  // namespace pomnet

int main(int argc, char** argv) { return pomnet::run(argc, argv); }
