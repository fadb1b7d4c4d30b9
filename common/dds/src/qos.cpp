#include "pomnet/dds/qos.hpp"

namespace pomnet::dds {

namespace fdds = eprosima::fastdds::dds;

namespace {

// A dead owner (kill -9, power cut, link down) loses its instances when the
// reader has had no sample from it for one lease. MANUAL_BY_TOPIC: every
// write asserts the writer's liveliness, and the reader tracks each writer
// on its own. Not AUTOMATIC: in Fast DDS 2.9 an AUTOMATIC assertion from any
// live participant (the standby) keeps every AUTOMATIC writer of the reader
// alive, so a killed primary kept its rooms until its participant lease
// (20 s) ran out (eProsima/Fast-DDS#4373, fixed in 2.10.x+ by #4501).
// A fusion server writes 25 sets/s, so 750 ms is ~18 missed sets.
const eprosima::fastrtps::Duration_t kResultLivelinessLease(0, 750'000'000);

template <typename Qos>
void apply(Qos& q, QosClass c, int depth) {
  switch (c) {
    case QosClass::kSensorStream:
      q.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
      q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
      break;
    case QosClass::kResult:
      q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
      q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
      // A standby fusion server publishes the same room (same key) with a
      // lower strength; readers see only the strongest live writer. Readers
      // must ask for EXCLUSIVE too, or they do not match these writers.
      q.ownership().kind = fdds::EXCLUSIVE_OWNERSHIP_QOS;
      q.liveliness().kind = fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
      q.liveliness().lease_duration = kResultLivelinessLease;
      break;
    case QosClass::kStatus:
      q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
      q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
      break;
  }
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = depth;
  // Fast DDS defaults to 10 instances per writer/reader: the 11th tag, camera
  // or node would be refused (write() fails). Keys are unbounded here; depth
  // bounds each instance. 0 = unlimited in Fast DDS.
  q.resource_limits().max_instances = 0;
  q.resource_limits().max_samples = 0;
  q.resource_limits().max_samples_per_instance = depth;
  // Samples carry unbounded sequences (masks, maps): let the history grow its
  // buffers instead of preallocating the worst case.
  q.endpoint().history_memory_policy =
      eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
}

}  // namespace

fdds::DataWriterQos default_writer_qos(QosClass c, int depth) {
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  apply(q, c, depth);
  // Never block the producer: a reliable writer whose history is full drops
  // its oldest sample (keep-last) rather than waiting long on slow readers.
  q.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(0, 100'000'000);
  return q;
}

fdds::DataWriterQos with_ownership_strength(fdds::DataWriterQos qos, std::uint32_t strength) {
  qos.ownership_strength().value = strength;
  return qos;
}

fdds::DataReaderQos default_reader_qos(QosClass c, int depth) {
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  apply(q, c, depth);
  return q;
}

}  // namespace pomnet::dds
