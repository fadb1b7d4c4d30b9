#pragma once
// Parsers for the three edge-uwb inputs. Pure: no DDS, no protobuf, no
// logging; they take untrusted bytes and never read out of bounds, throw or
// crash, whatever the input (a libFuzzer target checks it: tests/uwb).
//
// 1. DIMENSION4-style UDP location packet, exactly 40 bytes:
//      offset size  field
//       0      2    protocol id   0xE298
//       2      2    message id    0x026B
//       4      8    tag id        (unsigned)
//      12      4    flags         (0 = not a valid reading)
//      16      4    x             IEEE float32, RTLS frame, metres
//      20      4    y
//      24      4    z
//      28      4    variance      m^2 (sigma = sqrt(variance))
//      32      8    time          nanoseconds since the RTLS epoch (signed)
//    Network (big-endian) byte order by default, little-endian on request.
//    UTC ns = time + PacketOptions::epoch_offset_ns.
// 2. Text line (TCP "text over socket", CR LF endings) and
// 3. CSV log line: comma-separated  tag,time,x,y,z,f6
//      tag   decimal unsigned 64-bit id
//      time  integer: nanoseconds (UTC, after epoch offset);
//            with a '.': seconds (e.g. 1700000000.250)
//      x,y,z RTLS frame, metres
//      f6    variance (m^2), sigma (m) or quality (0..1), per LineOptions
//    Spaces around fields are allowed. A line without any comma (keep-alive,
//    "KA", empty) and a header line starting with "tag," are ignored.
//    The CSV log (the simulator's UWB log) has the header
//      tag,time_ns,x,y,z,sigma
//    and f6 = sigma.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>

#include "pomnet/clock.hpp"

namespace pomnet::edge_uwb {

inline constexpr std::uint16_t kProtocolId = 0xE298;
inline constexpr std::uint16_t kMessageId = 0x026B;
inline constexpr std::size_t kPacketSize = 40;

// Why a reading was dropped. Each has a counter "dropped_<name>".
enum class DropReason : int {
  kShortPacket,
  kLongPacket,
  kWrongProtocol,
  kWrongMessage,
  kMalformedLine,
  kInvalidFlag,
  kNotFinite,
  kNegativeVariance,
  kOutsideRoom,
  kTimeSkew,
  kDuplicate,
  kOutOfOrder,
  kUnknownTag,
};
inline constexpr int kDropReasonCount = 13;
// "short_packet", "long_packet", ..., stable names used in counters.
std::string_view drop_reason_name(DropReason r);

// A reading as the RTLS reported it, before validation and transform.
struct RawReading {
  std::uint64_t tag = 0;
  std::uint32_t flags = 1;  // text inputs have no flags: 1 (valid)
  TimeNs time_ns = 0;       // UTC ns
  double x = 0, y = 0, z = 0;  // RTLS frame, metres
  enum class Spread { kNone, kVariance, kSigma };
  Spread spread = Spread::kNone;  // what `spread_value` is
  double spread_value = 0;        // variance (m^2) or sigma (m), as reported
  double quality = 0;             // 0..1 as reported; 0 when not given
};

struct Parsed {
  enum class Kind { kReading, kIgnored, kDropped };
  Kind kind = Kind::kDropped;
  RawReading reading;               // when kReading
  DropReason reason = DropReason::kMalformedLine;  // when kDropped

  static Parsed dropped(DropReason r) { return Parsed{Kind::kDropped, {}, r}; }
  static Parsed ignored() { return Parsed{Kind::kIgnored, {}, DropReason::kMalformedLine}; }
};

enum class ByteOrder { kNetwork, kLittleEndian };

struct PacketOptions {
  ByteOrder byte_order = ByteOrder::kNetwork;
  TimeNs epoch_offset_ns = 0;  // added to the packet time to get UTC ns
};

enum class SixthField { kVariance, kSigma, kQuality };

struct LineOptions {
  SixthField sixth = SixthField::kVariance;
  TimeNs epoch_offset_ns = 0;  // added to the line time to get UTC ns
};

// The CSV log's options: sixth field sigma, UTC times.
inline LineOptions csv_log_options() { return LineOptions{SixthField::kSigma, 0}; }

Parsed parse_packet(std::span<const std::uint8_t> bytes, const PacketOptions& options = {});
// `line` without its line ending (a trailing CR is tolerated).
Parsed parse_line(std::string_view line, const LineOptions& options = {});

// Cuts a TCP byte stream into lines, whatever its segmentation: '\n' ends a
// line (a CR before it stays, parse_line tolerates it). A line longer than
// `max_line` bytes is reported once as oversize, as soon as it passes the
// bound, and the rest of it, up to its newline, is discarded; memory stays
// bounded by max_line. The lines and oversize reports of a stream are the
// same however it is split into feed() calls (a libFuzzer target checks it).
class LineFramer {
 public:
  static constexpr std::size_t kDefaultMaxLine = 4096;
  explicit LineFramer(std::size_t max_line = kDefaultMaxLine) : max_line_(max_line) {}
  // on_line gets each complete line (without its '\n'), valid during the
  // call; on_oversize is called once per line over the bound.
  void feed(std::string_view data, const std::function<void(std::string_view)>& on_line,
            const std::function<void()>& on_oversize);
  // A new connection: forgets a partial line.
  void reset() {
    pending_.clear();
    discarding_ = false;
  }
  std::size_t pending_size() const { return pending_.size(); }

 private:
  std::size_t max_line_;
  std::string pending_;
  bool discarding_ = false;  // inside an oversize line, until its newline
};

// Encodes a packet (for tests, the bench and simulators).
struct PacketFields {
  std::uint16_t protocol = kProtocolId;
  std::uint16_t message = kMessageId;
  std::uint64_t tag = 0;
  std::uint32_t flags = 1;
  float x = 0, y = 0, z = 0, variance = 0;
  std::int64_t time = 0;
};
void encode_packet(const PacketFields& f, std::span<std::uint8_t, kPacketSize> out,
                   ByteOrder order = ByteOrder::kNetwork);

}  // namespace pomnet::edge_uwb
