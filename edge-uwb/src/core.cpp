#include "pomnet/edge_uwb/core.hpp"

#include <charconv>
#include <cmath>
#include <numbers>

namespace pomnet::edge_uwb {

RoomFrame::RoomFrame(Params p) : p_(std::move(p)) {
  const double a = p_.yaw_deg * std::numbers::pi / 180.0;
  cos_ = std::cos(a);
  sin_ = std::sin(a);
}

Result<RoomFrame> RoomFrame::from_room(const config::Room& room) {
  Params p;
  p.room_id = room.id();
  const auto& g = room.grid();
  p.xmin = g.origin_x();
  p.ymin = g.origin_y();
  p.xmax = g.origin_x() + g.size_x();
  p.ymax = g.origin_y() + g.size_y();
  const auto& u = room.uwb();
  p.yaw_deg = u.yaw_deg();
  p.scale = u.scale();
  p.translation = {u.translation().x(), u.translation().y(), u.translation().z()};
  p.margin = u.margin();
  if (!(p.scale > 0) || !std::isfinite(p.scale)) {
    return Status::error("room '" + room.id() + "': uwb.scale must be > 0, got " + std::to_string(p.scale));
  }
  if (!(p.margin >= 0)) {
    return Status::error("room '" + room.id() + "': uwb.margin must be >= 0, got " + std::to_string(p.margin));
  }
  for (int i = 0; i < u.tags_size(); ++i) {
    const std::string& id = u.tags(i).id();
    std::uint64_t tag = 0;
    const auto [ptr, ec] = std::from_chars(id.data(), id.data() + id.size(), tag);
    if (id.empty() || ec != std::errc() || ptr != id.data() + id.size()) {
      return Status::error("room '" + room.id() + "': uwb.tags[" + std::to_string(i) + "].id: '" + id +
                           "' is not a decimal 64-bit tag id");
    }
    p.persons[tag] = u.tags(i).person();
  }
  return RoomFrame(std::move(p));
}

std::array<double, 3> RoomFrame::to_room(double x, double y, double z) const {
  const double sx = p_.scale * x, sy = p_.scale * y, sz = p_.scale * z;
  return {cos_ * sx - sin_ * sy + p_.translation[0], sin_ * sx + cos_ * sy + p_.translation[1],
          sz + p_.translation[2]};
}

bool RoomFrame::inside(double x, double y) const {
  return x >= p_.xmin - p_.margin && x <= p_.xmax + p_.margin && y >= p_.ymin - p_.margin &&
         y <= p_.ymax + p_.margin;
}

const std::string* RoomFrame::person(std::uint64_t tag) const {
  auto it = p_.persons.find(tag);
  return it == p_.persons.end() ? nullptr : &it->second;
}

Validator::Validator(RoomFrame frame, ValidatorOptions options, dds::StatusRegistry& registry,
                     const Clock& clock)
    : frame_(std::move(frame)),
      options_(options),
      clock_(clock),
      in_(registry.counter("readings_in")),
      ignored_(registry.counter("ignored_lines")),
      accepted_(registry.counter("accepted")),
      dropped_total_(registry.counter("dropped_total")) {
  for (int i = 0; i < kDropReasonCount; ++i) {
    dropped_[static_cast<std::size_t>(i)] =
        &registry.counter("dropped_" + std::string(drop_reason_name(static_cast<DropReason>(i))));
  }
}

std::optional<Reading> Validator::drop(DropReason r) {
  dropped_[static_cast<std::size_t>(r)]->inc();
  dropped_total_.inc();
  return std::nullopt;
}

std::optional<Reading> Validator::process(const Parsed& parsed) {
  if (parsed.kind == Parsed::Kind::kIgnored) {
    ignored_.inc();
    return std::nullopt;
  }
  in_.inc();
  if (parsed.kind == Parsed::Kind::kDropped) return drop(parsed.reason);
  const RawReading& r = parsed.reading;
  if (r.flags == 0) return drop(DropReason::kInvalidFlag);
  if (!std::isfinite(r.x) || !std::isfinite(r.y) || !std::isfinite(r.z) || !std::isfinite(r.quality) ||
      (r.spread != RawReading::Spread::kNone && !std::isfinite(r.spread_value))) {
    return drop(DropReason::kNotFinite);
  }
  if (r.spread != RawReading::Spread::kNone && r.spread_value < 0) return drop(DropReason::kNegativeVariance);
  const std::string* person = frame_.person(r.tag);
  if (person == nullptr && options_.drop_unknown_tags) return drop(DropReason::kUnknownTag);
  const auto p = frame_.to_room(r.x, r.y, r.z);
  if (!frame_.inside(p[0], p[1])) return drop(DropReason::kOutsideRoom);
  if (options_.max_skew_ns > 0) {
    const TimeNs now = clock_.now_ns();
    TimeNs d = 0;
    if (__builtin_sub_overflow(r.time_ns, now, &d) || d > options_.max_skew_ns || d < -options_.max_skew_ns) {
      return drop(DropReason::kTimeSkew);
    }
  }
  // Duplicates and stale readings, per tag. The table is bounded: a flood of
  // made-up tag ids clears it rather than growing it without limit.
  if (auto it = last_time_.find(r.tag); it != last_time_.end()) {
    if (r.time_ns == it->second) return drop(DropReason::kDuplicate);
    if (r.time_ns < it->second) return drop(DropReason::kOutOfOrder);
    it->second = r.time_ns;
  } else {
    if (last_time_.size() >= 10'000) last_time_.clear();
    last_time_.emplace(r.tag, r.time_ns);
  }
  Reading out;
  out.tag = r.tag;
  if (person != nullptr) out.person = *person;
  out.time_ns = r.time_ns;
  out.x = p[0];
  out.y = p[1];
  out.z = p[2];
  double sigma = options_.default_sigma;
  if (r.spread == RawReading::Spread::kVariance) sigma = std::sqrt(r.spread_value) * frame_.scale();
  if (r.spread == RawReading::Spread::kSigma) sigma = r.spread_value * frame_.scale();
  out.sigma = sigma;
  out.quality = static_cast<float>(std::clamp(r.quality, 0.0, 1.0));
  accepted_.inc();
  return out;
}

}  // namespace pomnet::edge_uwb
