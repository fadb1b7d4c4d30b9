#include "pomnet/record/record_common.hpp"

#include <cerrno>

#include <sys/prctl.h>
#include <time.h>

#include <thread>

namespace pomnet::record {
namespace {
struct Embedded {
  std::string_view type;
  std::string_view text;
};
#define POMNET_IDL_SCHEMA(type, text) Embedded{type, text},
constexpr Embedded kSchemas[] = {
#include "pomnet/record/idl_schemas.inc"
};
#undef POMNET_IDL_SCHEMA
}  // namespace

std::string_view idl_schema(std::string_view type_name) {
  for (const auto& e : kSchemas)
    if (e.type == type_name) return e.text;
  return {};
}

std::string_view qos_class_name(dds::QosClass c) {
  switch (c) {
    case dds::QosClass::kSensorStream: return "sensor-stream";
    case dds::QosClass::kResult: return "result";
    case dds::QosClass::kStatus: return "status";
  }
  return "";
}

const std::vector<TopicInfo>& all_topics() {
  static const std::vector<TopicInfo> topics = {
      {dds::kSilhouettesTopic, dds::kSilhouetteType, dds::QosClass::kSensorStream},
      {dds::kUwbTopic, dds::kUwbReadingType, dds::QosClass::kSensorStream},
      {dds::kOccupancyTopic, dds::kOccupancyMapType, dds::QosClass::kResult},
      {dds::kDetectionsTopic, dds::kDetectionsType, dds::QosClass::kResult},
      {dds::kTracksTopic, dds::kTracksType, dds::QosClass::kResult},
      {dds::kStatusTopic, dds::kNodeStatusType, dds::QosClass::kStatus},
  };
  return topics;
}

void sleep_until_precise(std::chrono::steady_clock::time_point deadline, std::chrono::microseconds spin) {
  // Timer slack 1 ns (default 50 us) for this thread, once.
  static thread_local const bool slack = [] { return prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL) == 0; }();
  (void)slack;
  const auto wake = deadline - spin;
  if (std::chrono::steady_clock::now() < wake) {
    // An absolute CLOCK_MONOTONIC sleep (steady_clock is CLOCK_MONOTONIC on
    // Linux): no drift from computing a relative duration late.
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(wake.time_since_epoch()).count();
    timespec ts{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }
  while (std::chrono::steady_clock::now() < deadline) std::this_thread::yield();
}

std::vector<std::string> split_list(std::string_view text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::size_t end = comma == std::string_view::npos ? text.size() : comma;
    if (end > start) out.emplace_back(text.substr(start, end - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

}  // namespace pomnet::record
