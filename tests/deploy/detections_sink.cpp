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
#include "pomnet/record/option_parser.hpp"

namespace pomnet {
namespace {

int run(int argc, char** argv) {
  std::string room;
  double seconds = 10;
  dds::ParticipantOptions dds_options;
  dds_options.name = "deploy-detections-sink";
  try {
    record::OptionParser parser("deploy_detections_sink", "--room ID [options]",
                                "Prints one line per Detections sample of a room as it arrives.");
    parser.text("--room", "ID", "the room", room)
        .number("--seconds", "S", "how long to listen (default 10)", seconds)
        .participant(dds_options);
    if (!parser.parse(argc, argv)) return 0;
    if (room.empty()) throw std::invalid_argument("--room is required");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "deploy_detections_sink: %s\n", e.what());
    return 2;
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
