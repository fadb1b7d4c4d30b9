#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "uwb_test_util.hpp"

namespace pomnet::edge_uwb {
namespace {

using test::lab_params;
using test::packet;

constexpr TimeNs kNow = 1'700'000'000 * kNsPerSecond;

PacketFields valid(std::uint64_t tag = 1001, TimeNs t = kNow) {
  PacketFields f;
  f.tag = tag;
  f.flags = 1;
  f.x = 1.0f;
  f.y = 0.0f;
  f.z = 0.5f;
  f.variance = 0.01f;
  f.time = t;
  return f;
}

TEST(Packet, ParsesNetworkOrder) {
  const auto b = packet(valid());
  // Spot-check the wire layout: big-endian protocol id first.
  EXPECT_EQ(b[0], 0xE2);
  EXPECT_EQ(b[1], 0x98);
  EXPECT_EQ(b[2], 0x02);
  EXPECT_EQ(b[3], 0x6B);
  const Parsed p = parse_packet(b);
  ASSERT_EQ(p.kind, Parsed::Kind::kReading);
  EXPECT_EQ(p.reading.tag, 1001u);
  EXPECT_EQ(p.reading.time_ns, kNow);
  EXPECT_FLOAT_EQ(static_cast<float>(p.reading.x), 1.0f);
  EXPECT_FLOAT_EQ(static_cast<float>(p.reading.spread_value), 0.01f);
}

TEST(Packet, ByteSwappedIsRejectedUnlessAskedFor) {
  const auto b = packet(valid(), ByteOrder::kLittleEndian);
  EXPECT_EQ(parse_packet(b).reason, DropReason::kWrongProtocol);
  const Parsed p = parse_packet(b, {.byte_order = ByteOrder::kLittleEndian, .epoch_offset_ns = 0});
  ASSERT_EQ(p.kind, Parsed::Kind::kReading);
  EXPECT_EQ(p.reading.tag, 1001u);
}

TEST(Packet, StructuralErrors) {
  auto b = packet(valid());
  EXPECT_EQ(parse_packet(std::span(b.data(), 39)).reason, DropReason::kShortPacket);
  EXPECT_EQ(parse_packet(std::span(b.data(), 0)).reason, DropReason::kShortPacket);
  b.push_back(0);
  EXPECT_EQ(parse_packet(b).reason, DropReason::kLongPacket);
  auto f = valid();
  f.protocol = 0x1234;
  EXPECT_EQ(parse_packet(packet(f)).reason, DropReason::kWrongProtocol);
  f = valid();
  f.message = 0x0001;
  EXPECT_EQ(parse_packet(packet(f)).reason, DropReason::kWrongMessage);
}

TEST(Packet, EpochOffsetAndOverflow) {
  const Parsed p = parse_packet(packet(valid(1, 5)), {.byte_order = ByteOrder::kNetwork, .epoch_offset_ns = 10});
  EXPECT_EQ(p.reading.time_ns, 15);
  const Parsed o = parse_packet(packet(valid(1, std::numeric_limits<std::int64_t>::max())),
                                {.byte_order = ByteOrder::kNetwork, .epoch_offset_ns = 10});
  EXPECT_EQ(o.reason, DropReason::kTimeSkew);
}

TEST(Line, ParsesTextAndCsvLines) {
  Parsed p = parse_line("1001, 1700000000.25, 1.5, -2, 0.5, 0.04\r");
  ASSERT_EQ(p.kind, Parsed::Kind::kReading);
  EXPECT_EQ(p.reading.tag, 1001u);
  EXPECT_EQ(p.reading.time_ns, 1'700'000'000'250'000'000);
  EXPECT_DOUBLE_EQ(p.reading.y, -2.0);
  EXPECT_EQ(p.reading.spread, RawReading::Spread::kVariance);
  p = parse_line("7,1700000000000000001,1,2,3,0.2", csv_log_options());
  ASSERT_EQ(p.kind, Parsed::Kind::kReading);
  EXPECT_EQ(p.reading.time_ns, 1'700'000'000'000'000'001);
  EXPECT_EQ(p.reading.spread, RawReading::Spread::kSigma);
  p = parse_line("7,1,1,2,3,0.7", {.sixth = SixthField::kQuality, .epoch_offset_ns = 0});
  EXPECT_DOUBLE_EQ(p.reading.quality, 0.7);
  EXPECT_EQ(p.reading.spread, RawReading::Spread::kNone);
}

TEST(Line, KeepAliveHeaderAndMalformed) {
  EXPECT_EQ(parse_line("").kind, Parsed::Kind::kIgnored);
  EXPECT_EQ(parse_line("KA\r").kind, Parsed::Kind::kIgnored);
  EXPECT_EQ(parse_line("tag,time_ns,x,y,z,sigma").kind, Parsed::Kind::kIgnored);
  for (const char* bad : {"1,2,3", "1,2,3,4,5,6,7", "x,1,1,1,1,1", "1,1,1,1,1,", "-1,1,1,1,1,1", "1,1,1e,1,1,1",
                          "1,,1,1,1,1", "99999999999999999999,1,1,1,1,1", "1,1.5.5,1,1,1,1"}) {
    EXPECT_EQ(parse_line(bad).reason, DropReason::kMalformedLine) << bad;
    EXPECT_EQ(parse_line(bad).kind, Parsed::Kind::kDropped) << bad;
  }
  // nan and inf parse, to be dropped as not finite by the validator.
  EXPECT_EQ(parse_line("1,1,nan,1,1,1").kind, Parsed::Kind::kReading);
  EXPECT_EQ(parse_line("1,1,1,inf,1,1").kind, Parsed::Kind::kReading);
}

// The TCP stream's framing (LineFramer, fuzzed by tests/uwb/fuzz_tcp_lines.cpp):
// the same lines however the stream is cut, CR left for parse_line, a line
// over the bound reported once and skipped to its newline.
TEST(LineFramer, SameLinesWhateverTheSegmentsAndOversizeOnce) {
  const std::string stream = "1,2,3,4,5,6\r\n" + std::string(50, 'x') + "\n\nKA\r\n7,8,9,1,2,3";
  auto frame = [&](std::size_t piece) {
    std::vector<std::string> out;
    LineFramer framer(20);
    for (std::size_t i = 0; i < stream.size(); i += piece) {
      framer.feed(
          std::string_view(stream).substr(i, piece),
          [&](std::string_view l) { out.emplace_back(l); },
          [&] { out.emplace_back("<oversize>"); });
      EXPECT_LE(framer.pending_size(), 20u);
    }
    return out;
  };
  const std::vector<std::string> expected{"1,2,3,4,5,6\r", "<oversize>", "", "KA\r"};
  for (std::size_t piece : {std::size_t{1}, std::size_t{3}, std::size_t{7}, stream.size()})
    EXPECT_EQ(frame(piece), expected) << piece;
  // The unfinished last line waits; reset() forgets it (a new connection).
  LineFramer framer(20);
  framer.feed(
      "7,8,9", [](std::string_view) { FAIL(); }, [] { FAIL(); });
  EXPECT_EQ(framer.pending_size(), 5u);
  framer.reset();
  EXPECT_EQ(framer.pending_size(), 0u);
  // Exactly the bound is a line; one more byte is oversize.
  std::vector<std::string> got;
  LineFramer edge(4);
  edge.feed(
      "abcd\nabcde\nab\n", [&](std::string_view l) { got.emplace_back(l); },
      [&] { got.emplace_back("!"); });
  EXPECT_EQ(got, (std::vector<std::string>{"abcd", "!", "ab"}));
}

TEST(RoomFrame, TransformAndBounds) {
  const RoomFrame f(lab_params());
  const auto p = f.to_room(1, 0, 0.5);
  EXPECT_NEAR(p[0], 1.0, 1e-12);
  EXPECT_NEAR(p[1], 4.0, 1e-12);
  EXPECT_NEAR(p[2], 1.0, 1e-12);
  EXPECT_TRUE(f.inside(-0.5, 7.5));
  EXPECT_FALSE(f.inside(-0.51, 3));
  ASSERT_NE(f.person(1001), nullptr);
  EXPECT_EQ(*f.person(1001), "alice");
  EXPECT_EQ(f.person(5), nullptr);
}

TEST(RoomFrame, FromRoomDescription) {
  config::Room room;
  room.set_id("r1");
  room.mutable_grid()->set_size_x(4);
  room.mutable_grid()->set_size_y(3);
  room.mutable_grid()->set_cell_size(0.2);
  room.mutable_uwb()->set_yaw_deg(180);
  room.mutable_uwb()->mutable_translation()->set_x(4);
  auto* t = room.mutable_uwb()->add_tags();
  t->set_id("42");
  t->set_person("zoe");
  auto f = RoomFrame::from_room(room);
  ASSERT_TRUE(f.ok()) << f.error();
  const auto p = f->to_room(1, -1, 0);
  EXPECT_NEAR(p[0], 3.0, 1e-12);
  EXPECT_NEAR(p[1], 1.0, 1e-12);
  EXPECT_EQ(*f->person(42), "zoe");
  t->set_id("tag-a");
  auto bad = RoomFrame::from_room(room);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().find("uwb.tags[0].id"), std::string::npos) << bad.error();
}

class ValidatorTest : public ::testing::Test {
 protected:
  dds::StatusRegistry registry;
  ManualClock clock{kNow};
  Validator v{RoomFrame(lab_params()), ValidatorOptions{}, registry, clock};
  std::uint64_t dropped(DropReason r) {
    return registry.counter_value("dropped_" + std::string(drop_reason_name(r)));
  }
};

TEST_F(ValidatorTest, ValidReadingIsTransformed) {
  const auto r = v.process(parse_packet(packet(valid())));
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->tag, 1001u);
  EXPECT_EQ(r->person, "alice");
  EXPECT_NEAR(r->x, 1.0, 1e-6);
  EXPECT_NEAR(r->y, 4.0, 1e-6);
  EXPECT_NEAR(r->z, 1.0, 1e-6);
  EXPECT_NEAR(r->sigma, 0.2, 1e-6);  // sqrt(0.01) * scale 2
  EXPECT_EQ(registry.counter_value("accepted"), 1u);
}

TEST_F(ValidatorTest, EveryDropHasItsReason) {
  auto f = valid();
  f.flags = 0;
  EXPECT_FALSE(v.process(parse_packet(packet(f))));
  EXPECT_EQ(dropped(DropReason::kInvalidFlag), 1u);
  f = valid();
  f.x = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(v.process(parse_packet(packet(f))));
  f = valid();
  f.variance = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(v.process(parse_packet(packet(f))));
  EXPECT_EQ(dropped(DropReason::kNotFinite), 2u);
  f = valid();
  f.variance = -0.1f;
  EXPECT_FALSE(v.process(parse_packet(packet(f))));
  EXPECT_EQ(dropped(DropReason::kNegativeVariance), 1u);
  f = valid();
  f.y = 5;  // room x = 1 - 10 = -9
  EXPECT_FALSE(v.process(parse_packet(packet(f))));
  EXPECT_EQ(dropped(DropReason::kOutsideRoom), 1u);
  f = valid(1001, kNow + 3 * kNsPerSecond);
  EXPECT_FALSE(v.process(parse_packet(packet(f))));
  f = valid(1001, std::numeric_limits<std::int64_t>::min());
  EXPECT_FALSE(v.process(parse_packet(packet(f))));
  EXPECT_EQ(dropped(DropReason::kTimeSkew), 2u);
  EXPECT_TRUE(v.process(parse_packet(packet(valid(1001, kNow)))));
  EXPECT_FALSE(v.process(parse_packet(packet(valid(1001, kNow)))));
  EXPECT_EQ(dropped(DropReason::kDuplicate), 1u);
  EXPECT_FALSE(v.process(parse_packet(packet(valid(1001, kNow - 1)))));
  EXPECT_EQ(dropped(DropReason::kOutOfOrder), 1u);
  EXPECT_TRUE(v.process(parse_packet(packet(valid(1002, kNow)))));  // another tag, same time
  EXPECT_FALSE(v.process(parse_line("garbage,1,2,3,4,5")));
  EXPECT_EQ(dropped(DropReason::kMalformedLine), 1u);
  EXPECT_FALSE(v.process(parse_line("KA")));
  EXPECT_EQ(registry.counter_value("ignored_lines"), 1u);
  EXPECT_EQ(registry.counter_value("readings_in"), 12u);
  EXPECT_EQ(registry.counter_value("accepted"), 2u);
  EXPECT_EQ(registry.counter_value("dropped_total"), 10u);
}

TEST(Validator, UnknownTagsAndSkewOff) {
  dds::StatusRegistry registry;
  ManualClock clock(0);
  ValidatorOptions o;
  o.max_skew_ns = 0;
  o.drop_unknown_tags = true;
  Validator v(RoomFrame(lab_params()), o, registry, clock);
  EXPECT_TRUE(v.process(parse_packet(packet(valid(1001, kNow)))));  // far from clock 0, check off
  EXPECT_FALSE(v.process(parse_packet(packet(valid(77, kNow)))));
  EXPECT_EQ(registry.counter_value("dropped_unknown_tag"), 1u);
}

TEST(Parsers, NeverCrashOnRandomBytes) {
  std::uint64_t s = 12345;
  auto next = [&] {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    return s;
  };
  dds::StatusRegistry registry;
  ManualClock clock(kNow);
  Validator v(RoomFrame(lab_params()), ValidatorOptions{}, registry, clock);
  std::vector<std::uint8_t> buf;
  for (int i = 0; i < 20000; ++i) {
    buf.resize(next() % 48);
    for (auto& b : buf) b = static_cast<std::uint8_t>(next());
    if (buf.size() >= 4 && (i & 1)) {  // valid header, random body
      buf[0] = 0xE2, buf[1] = 0x98, buf[2] = 0x02, buf[3] = 0x6B;
    }
    v.process(parse_packet(buf));
    v.process(parse_line(std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size())));
  }
  SUCCEED();
}

}  // namespace
}  // namespace pomnet::edge_uwb
