#include "pomnet/edge_uwb/parse.hpp"

#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

namespace pomnet::edge_uwb {

std::string_view drop_reason_name(DropReason r) {
  switch (r) {
    case DropReason::kShortPacket: return "short_packet";
    case DropReason::kLongPacket: return "long_packet";
    case DropReason::kWrongProtocol: return "wrong_protocol";
    case DropReason::kWrongMessage: return "wrong_message";
    case DropReason::kMalformedLine: return "malformed_line";
    case DropReason::kInvalidFlag: return "invalid_flag";
    case DropReason::kNotFinite: return "not_finite";
    case DropReason::kNegativeVariance: return "negative_variance";
    case DropReason::kOutsideRoom: return "outside_room";
    case DropReason::kTimeSkew: return "time_skew";
    case DropReason::kDuplicate: return "duplicate";
    case DropReason::kOutOfOrder: return "out_of_order";
    case DropReason::kUnknownTag: return "unknown_tag";
  }
  return "unknown";
}

namespace {

template <typename U>
U load(const std::uint8_t* p, ByteOrder order) {
  U v = 0;
  for (std::size_t i = 0; i < sizeof(U); ++i) {
    const std::size_t shift = order == ByteOrder::kNetwork ? (sizeof(U) - 1 - i) * 8 : i * 8;
    v = static_cast<U>(v | (static_cast<U>(p[i]) << shift));
  }
  return v;
}

template <typename U>
void store(U v, std::uint8_t* p, ByteOrder order) {
  for (std::size_t i = 0; i < sizeof(U); ++i) {
    const std::size_t shift = order == ByteOrder::kNetwork ? (sizeof(U) - 1 - i) * 8 : i * 8;
    p[i] = static_cast<std::uint8_t>((v >> shift) & 0xff);
  }
}

float load_f32(const std::uint8_t* p, ByteOrder order) {
  return std::bit_cast<float>(load<std::uint32_t>(p, order));
}

// Adds without signed overflow; false when it would overflow.
bool add_ns(TimeNs a, TimeNs b, TimeNs& out) { return !__builtin_add_overflow(a, b, &out); }

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

bool parse_u64(std::string_view s, std::uint64_t& out) {
  s = trim(s);
  if (s.empty()) return false;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size();
}

// Accepts nan/inf spellings too, so that they are dropped as "not finite"
// rather than as malformed.
bool parse_double(std::string_view s, double& out) {
  s = trim(s);
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  if (ec == std::errc::result_out_of_range) {
    out = std::numeric_limits<double>::infinity();
    return p == s.data() + s.size();
  }
  return ec == std::errc() && p == s.data() + s.size();
}

bool parse_time(std::string_view s, TimeNs& out) {
  s = trim(s);
  if (s.find_first_of(".eE") == std::string_view::npos) {
    std::int64_t v = 0;
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc() || p != s.data() + s.size()) return false;
    out = v;
    return true;
  }
  double secs = 0;
  if (!parse_double(s, secs) || !std::isfinite(secs) || std::fabs(secs) > 9.2e9) return false;
  // Split so that the fraction keeps its nanoseconds.
  const double whole = std::floor(secs);
  out = static_cast<TimeNs>(whole) * kNsPerSecond + static_cast<TimeNs>(std::llround((secs - whole) * 1e9));
  return true;
}

}  // namespace

Parsed parse_packet(std::span<const std::uint8_t> b, const PacketOptions& options) {
  if (b.size() < kPacketSize) return Parsed::dropped(DropReason::kShortPacket);
  if (b.size() > kPacketSize) return Parsed::dropped(DropReason::kLongPacket);
  const ByteOrder o = options.byte_order;
  if (load<std::uint16_t>(&b[0], o) != kProtocolId) return Parsed::dropped(DropReason::kWrongProtocol);
  if (load<std::uint16_t>(&b[2], o) != kMessageId) return Parsed::dropped(DropReason::kWrongMessage);
  Parsed r{Parsed::Kind::kReading, {}, DropReason::kMalformedLine};
  RawReading& v = r.reading;
  v.tag = load<std::uint64_t>(&b[4], o);
  v.flags = load<std::uint32_t>(&b[12], o);
  v.x = load_f32(&b[16], o);
  v.y = load_f32(&b[20], o);
  v.z = load_f32(&b[24], o);
  v.spread = RawReading::Spread::kVariance;
  v.spread_value = load_f32(&b[28], o);
  const auto t = static_cast<std::int64_t>(load<std::uint64_t>(&b[32], o));
  if (!add_ns(t, options.epoch_offset_ns, v.time_ns)) return Parsed::dropped(DropReason::kTimeSkew);
  return r;
}

Parsed parse_line(std::string_view line, const LineOptions& options) {
  line = trim(line);
  if (line.find(',') == std::string_view::npos) return Parsed::ignored();  // keep-alive
  if (line.substr(0, 4) == "tag,") return Parsed::ignored();             // CSV header
  std::string_view f[6];
  std::size_t n = 0;
  while (true) {
    const std::size_t comma = line.find(',');
    if (n == 6) return Parsed::dropped(DropReason::kMalformedLine);  // too many fields
    f[n++] = line.substr(0, comma);
    if (comma == std::string_view::npos) break;
    line.remove_prefix(comma + 1);
  }
  if (n != 6) return Parsed::dropped(DropReason::kMalformedLine);
  Parsed r{Parsed::Kind::kReading, {}, DropReason::kMalformedLine};
  RawReading& v = r.reading;
  double sixth = 0;
  TimeNs t = 0;
  if (!parse_u64(f[0], v.tag) || !parse_time(f[1], t) || !parse_double(f[2], v.x) ||
      !parse_double(f[3], v.y) || !parse_double(f[4], v.z) || !parse_double(f[5], sixth)) {
    return Parsed::dropped(DropReason::kMalformedLine);
  }
  if (!add_ns(t, options.epoch_offset_ns, v.time_ns)) return Parsed::dropped(DropReason::kTimeSkew);
  switch (options.sixth) {
    case SixthField::kVariance:
      v.spread = RawReading::Spread::kVariance;
      v.spread_value = sixth;
      break;
    case SixthField::kSigma:
      v.spread = RawReading::Spread::kSigma;
      v.spread_value = sixth;
      break;
    case SixthField::kQuality:
      v.quality = sixth;
      break;
  }
  return r;
}

void LineFramer::feed(std::string_view data, const std::function<void(std::string_view)>& on_line,
                      const std::function<void()>& on_oversize) {
  while (!data.empty()) {
    const auto nl = data.find('\n');
    const std::string_view part = data.substr(0, nl);
    if (!discarding_) {
      if (part.size() > max_line_ - pending_.size()) {
        pending_.clear();
        discarding_ = true;
        on_oversize();
      } else {
        pending_.append(part);
      }
    }
    if (nl == std::string_view::npos) return;
    if (!discarding_) on_line(pending_);
    pending_.clear();
    discarding_ = false;
    data.remove_prefix(nl + 1);
  }
}

void encode_packet(const PacketFields& f, std::span<std::uint8_t, kPacketSize> out, ByteOrder o) {
  std::uint8_t* p = out.data();
  store(f.protocol, p + 0, o);
  store(f.message, p + 2, o);
  store(f.tag, p + 4, o);
  store(f.flags, p + 12, o);
  store(std::bit_cast<std::uint32_t>(f.x), p + 16, o);
  store(std::bit_cast<std::uint32_t>(f.y), p + 20, o);
  store(std::bit_cast<std::uint32_t>(f.z), p + 24, o);
  store(std::bit_cast<std::uint32_t>(f.variance), p + 28, o);
  store(static_cast<std::uint64_t>(f.time), p + 32, o);
}

}  // namespace pomnet::edge_uwb
