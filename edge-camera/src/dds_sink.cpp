#include "pomnet/edge_camera/dds_sink.hpp"

#include <algorithm>
#include <thread>

#include "pomnet/dds/partition.hpp"

namespace pomnet::edge_camera {

pomnet::Silhouette to_silhouette(const std::string& room, const std::string& camera,
                                 const SilhouetteFrame& frame) {
  pomnet::Silhouette s;
  s.room(room);
  s.camera(camera);
  s.schema_version(1);
  s.capture_time_ns(frame.capture_time_ns);
  s.frame_number(frame.frame_number);
  s.width(static_cast<uint16_t>(frame.width));
  s.height(static_cast<uint16_t>(frame.height));
  s.mask().assign(frame.mask.begin(), frame.mask.end());
  return s;
}

DdsSilhouetteSink::DdsSilhouetteSink(dds::Participant& participant, std::string room, std::string camera,
                                     std::chrono::milliseconds linger)
    : room_(std::move(room)), camera_(std::move(camera)), linger_(linger) {
  writer_ = std::make_unique<dds::Writer<pomnet::Silhouette>>(
      participant, dds::WriterOptions{.partitions = {dds::partition_for_room(room_)}, .qos = std::nullopt});
  sample_.room(room_);
  sample_.camera(camera_);
  sample_.schema_version(1);
}

DdsSilhouetteSink::~DdsSilhouetteSink() { close(); }

bool DdsSilhouetteSink::publish(const SilhouetteFrame& frame) {
  std::lock_guard lock(mutex_);
  if (!writer_) return false;
  // Reuse the sample (room and camera strings, the mask's capacity).
  sample_.capture_time_ns(frame.capture_time_ns);
  sample_.frame_number(frame.frame_number);
  sample_.width(static_cast<uint16_t>(frame.width));
  sample_.height(static_cast<uint16_t>(frame.height));
  sample_.mask().assign(frame.mask.begin(), frame.mask.end());
  const bool ok = writer_->write(sample_);
  if (ok) ++written_;
  return ok;
}

void DdsSilhouetteSink::flush() {
  {
    std::lock_guard lock(mutex_);
    if (!writer_) return;
    writer_->get().wait_for_acknowledgments(eprosima::fastrtps::Duration_t(1, 0));
  }
  std::this_thread::sleep_for(linger_);
}

void DdsSilhouetteSink::close() {
  std::lock_guard lock(mutex_);
  writer_.reset();
}

std::uint64_t DdsSilhouetteSink::written() const {
  std::lock_guard lock(mutex_);
  return written_;
}

void RegistryBridge::set_counter(const std::string& name, std::uint64_t value) {
  dds::StatusCounter& c = registry_.counter(name);
  const std::uint64_t now = c.value();
  if (value > now) c.inc(value - now);
}

void RegistryBridge::update(const StatsSnapshot& s) {
  set_counter("frames_in", s.frames_in);
  set_counter("published", s.published);
  set_counter("warmup", s.warmup);
  set_counter("bytes_published", s.bytes_published);
  set_counter("source_lost", s.source_lost);
  set_counter("reconnects", s.reconnects);
  set_counter("lighting_changes", s.lighting_changes);
  // Every drop reason has its counter from the start, so a monitor sees 0s.
  for (std::string_view reason :
       {kDropCorrupt, kDropWrongSize, kDropPublishFailed, kDropLightingChange, kDropDetectorFailed}) {
    registry_.counter("dropped_" + std::string(reason));
  }
  for (const auto& [reason, count] : s.dropped) set_counter("dropped_" + reason, count);
  registry_.gauge("fps").set(s.fps_in);
  registry_.gauge("fps_published").set(s.fps_published);
  registry_.gauge("processing_ms_p50").set(s.processing_ms_p50);
  registry_.gauge("processing_ms_p99").set(s.processing_ms_p99);
  registry_.gauge("processing_ms_max").set(s.processing_ms_max);
  registry_.gauge("last_frame_age_s").set(s.last_frame_age_s);
  registry_.set_state(std::string(to_string(s.state)));
  // Errors: RunStats keeps the newest few; copy those not copied yet.
  const std::uint64_t fresh = std::min<std::uint64_t>(s.errors_total - errors_seen_, s.errors.size());
  for (std::size_t i = s.errors.size() - fresh; i < s.errors.size(); ++i) registry_.add_error(s.errors[i]);
  errors_seen_ = s.errors_total;
}

}  // namespace pomnet::edge_camera
