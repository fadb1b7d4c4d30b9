// pomnet::mcap on in-memory buffers: round trip per compression, corrupt
// bytes, truncated files recovered up to the last complete chunk.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "pomnet/mcap/mcap.hpp"

namespace pomnet::mcap {
namespace {

WriterOptions options(Compression c, std::size_t chunk_size) {
  WriterOptions o;
  o.compression = c;
  o.chunk_size = chunk_size;
  return o;
}

struct Written {
  std::vector<std::uint8_t> bytes;
  std::vector<Message> messages;
};

Written write_file(Compression c, std::size_t chunk_size, int n, bool close = true) {
  BufferSink sink;
  Writer w(sink, options(c, chunk_size));
  const auto s1 = w.add_schema(Schema{0, "pomnet::A", "omgidl", "module pomnet { struct A { long x; }; };"});
  const auto s2 = w.add_schema(Schema{0, "pomnet::B", "omgidl", "module pomnet { struct B { double y; }; };"});
  const auto c1 = w.add_channel(Channel{0, s1, "a", "cdr", {{"qos", "sensor"}}});
  const auto c2 = w.add_channel(Channel{0, s2, "b", "cdr", {}});
  Written out;
  for (int i = 0; i < n; ++i) {
    Message m;
    m.channel_id = (i % 3 == 0) ? c2 : c1;
    m.sequence = static_cast<std::uint32_t>(i);
    m.log_time = 1'000'000'000ull + static_cast<std::uint64_t>(i) * 40'000'000ull;
    m.publish_time = m.log_time - 5;
    m.data = std::string(static_cast<std::size_t>(10 + i % 50), static_cast<char>('a' + i % 26));
    EXPECT_TRUE(w.write(m).ok());
    out.messages.push_back(m);
  }
  if (close) {
    EXPECT_TRUE(w.close().ok());
  } else {
    EXPECT_TRUE(w.flush_chunk().ok());
  }
  out.bytes = sink.data();
  return out;
}

void expect_same(const std::vector<Message>& a, const std::vector<Message>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].channel_id, b[i].channel_id) << i;
    EXPECT_EQ(a[i].sequence, b[i].sequence) << i;
    EXPECT_EQ(a[i].log_time, b[i].log_time) << i;
    EXPECT_EQ(a[i].publish_time, b[i].publish_time) << i;
    EXPECT_EQ(a[i].data, b[i].data) << i;
  }
}

class RoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(RoundTrip, EveryMessageSchemaAndChannelComesBack) {
  auto w = write_file(GetParam(), 1024, 500);
  auto f = read(w.bytes);
  ASSERT_TRUE(f.ok()) << f.error();
  EXPECT_TRUE(f->has_summary);
  EXPECT_FALSE(f->recovered);
  expect_same(f->messages, w.messages);
  ASSERT_EQ(f->schemas.size(), 2u);
  EXPECT_EQ(f->schemas.at(1).name, "pomnet::A");
  EXPECT_EQ(f->schemas.at(2).encoding, "omgidl");
  ASSERT_EQ(f->channels.size(), 2u);
  EXPECT_EQ(f->channels.at(1).metadata.at("qos"), "sensor");
  EXPECT_EQ(f->channels.at(2).topic, "b");
  EXPECT_EQ(f->statistics.message_count, 500u);
  EXPECT_EQ(f->statistics.channel_message_counts.at(2), 167u);
  EXPECT_EQ(f->statistics.message_start_time, 1'000'000'000ull);
  EXPECT_EQ(f->statistics.message_end_time, 1'000'000'000ull + 499ull * 40'000'000ull);
  EXPECT_GT(f->chunk_indexes.size(), 5u);  // 1 KiB chunks
  EXPECT_EQ(f->statistics.chunk_count, f->chunk_indexes.size());
  // Chunk indexes point at chunks and their message indexes.
  for (const auto& ci : f->chunk_indexes) {
    EXPECT_EQ(w.bytes[ci.chunk_start_offset], 0x06);
    for (const auto& [ch, off] : ci.message_index_offsets) EXPECT_EQ(w.bytes[off], 0x07) << ch;
    EXPECT_EQ(ci.compression, std::string(compression_name(GetParam())));
  }
}

INSTANTIATE_TEST_SUITE_P(Compressions, RoundTrip,
                         ::testing::Values(Compression::kNone, Compression::kZstd, Compression::kLz4));

TEST(Mcap, Crc32IsIeee) {
  const std::string s = "123456789";
  EXPECT_EQ(crc32(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()), 0xCBF43926u);
  // Incremental equals one-shot.
  const auto* p = reinterpret_cast<const std::uint8_t*>(s.data());
  EXPECT_EQ(crc32(p + 4, 5, crc32(p, 4)), 0xCBF43926u);
}

TEST(Mcap, LayoutStartsAndEndsWithMagicAndHasSummaryOffsets) {
  auto w = write_file(Compression::kNone, 1 << 20, 10);
  ASSERT_GT(w.bytes.size(), 16u);
  EXPECT_TRUE(std::equal(kMagic, kMagic + 8, w.bytes.begin()));
  EXPECT_TRUE(std::equal(kMagic, kMagic + 8, w.bytes.end() - 8));
  EXPECT_EQ(w.bytes[8], 0x01);                        // Header
  EXPECT_EQ(w.bytes[w.bytes.size() - 8 - 29], 0x02);  // Footer
  // Summary offset start from the footer points at a Summary Offset record.
  std::uint64_t so = 0;
  for (int i = 0; i < 8; ++i) so |= std::uint64_t{w.bytes[w.bytes.size() - 8 - 20 + 8 + i]} << (8 * i);
  EXPECT_EQ(w.bytes[so], 0x0E);
}

TEST(Mcap, EmptyFileIsValid) {
  BufferSink sink;
  Writer w(sink);
  ASSERT_TRUE(w.close().ok());
  auto f = read(sink.data());
  ASSERT_TRUE(f.ok()) << f.error();
  EXPECT_TRUE(f->has_summary);
  EXPECT_EQ(f->statistics.message_count, 0u);
}

TEST(Mcap, CorruptChunkByteIsACrcError) {
  auto w = write_file(Compression::kNone, 1024, 100);
  auto f0 = read(w.bytes);
  ASSERT_TRUE(f0.ok());
  auto bytes = w.bytes;
  const auto& ci = f0->chunk_indexes.at(1);
  bytes[ci.chunk_start_offset + ci.chunk_length - 3] ^= 0xFF;  // a payload byte
  auto f = read(bytes);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.error().find("CRC mismatch"), std::string::npos) << f.error();
  EXPECT_NE(f.error().find(std::to_string(ci.chunk_start_offset)), std::string::npos) << f.error();
}

TEST(Mcap, CorruptCompressedChunkIsAnError) {
  auto w = write_file(Compression::kZstd, 1024, 100);
  auto f0 = read(w.bytes);
  ASSERT_TRUE(f0.ok());
  auto bytes = w.bytes;
  const auto& ci = f0->chunk_indexes.at(0);
  bytes[ci.chunk_start_offset + ci.chunk_length - 10] ^= 0x5A;
  auto f = read(bytes);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.error().find("chunk at byte"), std::string::npos) << f.error();
}

TEST(Mcap, CorruptRecordLengthIsAnError) {
  auto w = write_file(Compression::kNone, 1024, 100);
  auto bytes = w.bytes;
  bytes[8 + 1 + 7] = 0x7F;  // Header length's top byte: absurd
  auto f = read(bytes);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.error().find("claims"), std::string::npos) << f.error();
}

TEST(Mcap, CorruptSummaryIsAnError) {
  auto w = write_file(Compression::kNone, 1024, 100);
  auto bytes = w.bytes;
  bytes[bytes.size() - 8 - 29 - 5] ^= 0x01;  // inside the summary offsets
  auto f = read(bytes);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.error().find("summary CRC mismatch"), std::string::npos) << f.error();
}

// Found by the fuzzer (tests/record/fuzz_mcap.cpp): a footer whose summary
// offsets start before its summary made the reader walk past the buffer.
TEST(Mcap, FooterWithSummaryOffsetsBeforeTheSummaryIsAnError) {
  auto w = write_file(Compression::kNone, 1024, 100);
  auto bytes = w.bytes;
  const std::size_t footer_body =
      bytes.size() - 8 - 20;  // summary_start, summary_offset_start, crc
  auto u64_at = [&](std::size_t i) {
    std::uint64_t v = 0;
    for (int b = 0; b < 8; ++b) v |= static_cast<std::uint64_t>(bytes[i + b]) << (8 * b);
    return v;
  };
  const std::uint64_t summary_start = u64_at(footer_body);
  ASSERT_GT(summary_start, 16u);
  const std::uint64_t bad = summary_start - 16;
  for (int b = 0; b < 8; ++b)
    bytes[footer_body + 8 + b] = static_cast<std::uint8_t>(bad >> (8 * b));
  for (int b = 0; b < 4; ++b)
    bytes[footer_body + 16 + b] = 0;  // no summary CRC: the offsets are read
  auto f = read(bytes);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.error().find("before the summary"), std::string::npos) << f.error();
}

// The first Chunk record's uncompressed_size field (after magic, header,
// and the schemas and channels written before it).
std::size_t first_chunk_uncompressed_size_field(const std::vector<std::uint8_t>& bytes) {
  std::size_t pos = 8;
  while (pos + 9 <= bytes.size()) {
    std::uint64_t len = 0;
    for (int b = 0; b < 8; ++b) len |= static_cast<std::uint64_t>(bytes[pos + 1 + b]) << (8 * b);
    if (bytes[pos] == 0x06) return pos + 9 + 16;
    pos += 9 + static_cast<std::size_t>(len);
  }
  ADD_FAILURE() << "no chunk";
  return 0;
}

// Found by the fuzzer: a chunk header claiming gigabytes made the reader
// allocate them before decompressing a byte; now the buffer grows with
// what the codec really gives, and the mismatch is an error.
TEST(Mcap, ChunkClaimingGigabytesIsAnErrorWithoutAllocatingThem) {
  for (auto c : {Compression::kNone, Compression::kZstd, Compression::kLz4}) {
    auto w = write_file(c, 1024, 100);
    auto bytes = w.bytes;
    const std::size_t field = first_chunk_uncompressed_size_field(bytes);
    ASSERT_GT(field, 0u);
    const std::uint64_t claim = std::uint64_t{15}
                                << 30;  // 15 GiB, under the 16 GiB plausibility bound
    for (int b = 0; b < 8; ++b) bytes[field + b] = static_cast<std::uint8_t>(claim >> (8 * b));
    auto f = read(bytes);
    ASSERT_FALSE(f.ok()) << compression_name(c);
    EXPECT_NE(f.error().find("header says " + std::to_string(claim)), std::string::npos)
        << f.error();
  }
}

TEST(Mcap, NotMcapIsAnError) {
  std::vector<std::uint8_t> junk(100, 'x');
  auto f = read(junk);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.error().find("magic"), std::string::npos);
  EXPECT_FALSE(read(junk.data(), 0).ok());
}

TEST(Mcap, FileWithoutSummaryIsRecoveredUpToLastCompleteChunk) {
  // A killed writer: chunks on disk, no DataEnd/summary/footer.
  auto w = write_file(Compression::kLz4, 1024, 300, /*close=*/false);
  auto f = read(w.bytes);
  ASSERT_TRUE(f.ok()) << f.error();
  EXPECT_TRUE(f->recovered);
  EXPECT_FALSE(f->has_summary);
  expect_same(f->messages, w.messages);
  EXPECT_EQ(f->statistics.message_count, 300u);
  EXPECT_EQ(f->channels.size(), 2u);
  EXPECT_EQ(f->schemas.size(), 2u);
}

TEST(Mcap, TruncatedAnywhereKeepsEveryCompleteChunk) {
  auto w = write_file(Compression::kZstd, 512, 300);
  auto full = read(w.bytes);
  ASSERT_TRUE(full.ok());
  for (std::size_t cut = 9; cut < w.bytes.size() - 1; cut += 37) {
    auto f = read(w.bytes.data(), cut);
    if (cut < 8 + 9) continue;  // not even a header
    ASSERT_TRUE(f.ok()) << "cut " << cut << ": " << f.error();
    EXPECT_TRUE(f->recovered);
    std::size_t expected = 0;
    // Every message of every chunk that ends before the cut is there, in order.
    std::uint64_t count = 0;
    for (const auto& ci : full->chunk_indexes)
      if (ci.chunk_start_offset + ci.chunk_length <= cut) ++expected;
    EXPECT_EQ(f->chunk_indexes.size(), expected) << cut;
    count = f->messages.size();
    ASSERT_LE(count, w.messages.size());
    for (std::size_t i = 0; i < count; ++i) EXPECT_EQ(f->messages[i].data, w.messages[i].data);
  }
}

// With chunk_duration, a writer that stops without closing (killed) leaves
// on disk every message but those of the last chunk_duration of log time,
// however large chunk_size is; a quiet input's open chunk is written once it
// is that old.
TEST(Mcap, ChunkDurationBoundsWhatAKilledWriterLoses) {
  BufferSink sink;
  WriterOptions o = options(Compression::kZstd, 64u << 20);
  o.chunk_duration_ns = 1'000'000'000;
  Writer w(sink, o);
  const auto schema = w.add_schema(Schema{0, "pomnet::A", "omgidl", "module pomnet { struct A { long x; }; };"});
  const auto channel = w.add_channel(Channel{0, schema, "a", "cdr", {}});
  constexpr std::uint64_t kStep = 40'000'000;  // 25 messages a second
  const std::uint64_t t0 = 5'000'000'000;
  for (std::uint64_t i = 0; i < 250; ++i)  // 10 s
    ASSERT_TRUE(w.write(channel, static_cast<std::uint32_t>(i), t0 + i * kStep, t0 + i * kStep,
                        reinterpret_cast<const std::uint8_t*>("abcdefgh"), 8).ok());
  auto killed = read(sink.data());  // no close(): as a killed recorder leaves it
  ASSERT_TRUE(killed.ok()) << killed.error();
  EXPECT_GE(killed->messages.size(), 250u - 26u) << "more than 1 s of messages lost";
  for (const auto& ci : killed->chunk_indexes)
    EXPECT_LE(ci.message_end_time - ci.message_start_time, o.chunk_duration_ns);
  // The input goes quiet: the open chunk is written when it is 1 s old.
  const std::uint64_t last = t0 + 249 * kStep;
  const auto before = read(sink.data())->messages.size();
  ASSERT_TRUE(w.flush_chunk_older_than_duration(last + kStep).ok());
  EXPECT_EQ(read(sink.data())->messages.size(), before) << "a young chunk stays open";
  const std::uint64_t open_since = t0 + before * kStep;
  ASSERT_TRUE(w.flush_chunk_older_than_duration(open_since + o.chunk_duration_ns).ok());
  EXPECT_EQ(read(sink.data())->messages.size(), 250u);
  // Without the duration the one 64 MB chunk is still open: everything lost.
  BufferSink sink2;
  Writer w2(sink2, options(Compression::kZstd, 64u << 20));
  const auto schema2 = w2.add_schema(Schema{0, "pomnet::A", "omgidl", "module pomnet { struct A { long x; }; };"});
  const auto channel2 = w2.add_channel(Channel{0, schema2, "a", "cdr", {}});
  for (std::uint64_t i = 0; i < 250; ++i)
    ASSERT_TRUE(w2.write(channel2, static_cast<std::uint32_t>(i), t0 + i * kStep, t0 + i * kStep,
                         reinterpret_cast<const std::uint8_t*>("abcdefgh"), 8).ok());
  EXPECT_EQ(read(sink2.data())->messages.size(), 0u);
}

TEST(Mcap, TruncationRefusedWhenRecoveryIsOff) {
  auto w = write_file(Compression::kNone, 1024, 50);
  auto f = read(w.bytes.data(), w.bytes.size() - 3, ReadOptions{true, false});
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.error().find("truncated"), std::string::npos);
}

TEST(Mcap, UnknownChannelIsRefused) {
  BufferSink sink;
  Writer w(sink);
  EXPECT_FALSE(w.write(Message{3, 0, 0, 0, {}}).ok());
}

TEST(Mcap, WriteErrorStillEndsTheFile) {
  // A sink that fails after a budget (a full disk) keeps what it took.
  class FullSink final : public Sink {
   public:
    explicit FullSink(std::size_t budget) : budget_(budget) {}
    Status write(const std::uint8_t* d, std::size_t n) override {
      if (fail_next_ || data_.size() + n > budget_) {
        fail_next_ = false;
        if (!failed_once_) {
          failed_once_ = true;
          return Status::error("No space left on device");
        }
      }
      data_.insert(data_.end(), d, d + n);
      return {};
    }
    Status flush() override { return {}; }
    std::vector<std::uint8_t> data_;
    std::size_t budget_;
    bool fail_next_ = false, failed_once_ = false;
  } sink(4000);
  Writer w(sink, options(Compression::kNone, 512));
  const auto c = w.add_channel(Channel{0, 0, "t", "cdr", {}});
  Status last;
  int written = 0;
  for (int i = 0; i < 1000 && last.ok(); ++i) {
    last = w.write(c, 0, static_cast<std::uint64_t>(i), 0, reinterpret_cast<const std::uint8_t*>("0123456789"), 10);
    if (last.ok()) ++written;
  }
  ASSERT_FALSE(last.ok());
  EXPECT_NE(last.message.find("No space"), std::string::npos);
  const Status closed = w.close();
  EXPECT_FALSE(closed.ok());  // reports the write error
  auto f = read(sink.data_);
  ASSERT_TRUE(f.ok()) << f.error();
  EXPECT_TRUE(f->has_summary);
  EXPECT_GT(f->messages.size(), 0u);
  EXPECT_LE(f->messages.size(), static_cast<std::size_t>(written));
}

std::string to_disk(const std::vector<std::uint8_t>& bytes, const std::string& name) {
  const auto path = std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()) + ".mcap");
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  return path.string();
}

std::vector<Message> all_from_reader(Reader& r) {
  std::vector<Message> out;
  Message m;
  while (true) {
    auto more = r.next(m);
    EXPECT_TRUE(more.ok()) << more.error();
    if (!more.ok() || !*more) break;
    out.push_back(m);
  }
  return out;
}

TEST(McapStreaming, ScanFileSeesEveryMessageAndValidates) {
  auto w = write_file(Compression::kZstd, 2048, 500);
  const auto path = to_disk(w.bytes, "scan");
  std::vector<Message> seen;
  auto f = scan_file(path, [&](const MessageView& m) {
    seen.push_back(to_message(m));
    return Status{};
  });
  ASSERT_TRUE(f.ok()) << f.error();
  EXPECT_TRUE(f->has_summary);
  EXPECT_TRUE(f->messages.empty());
  EXPECT_EQ(f->statistics.message_count, 500u);
  EXPECT_GT(f->chunk_indexes.size(), 5u);
  expect_same(seen, w.messages);
  // A flipped byte inside a chunk: the scan names the CRC.
  auto bad = w.bytes;
  bad[300] ^= 0x5A;
  const auto bad_path = to_disk(bad, "scan_bad");
  auto g = scan_file(bad_path, nullptr);
  EXPECT_FALSE(g.ok());
  std::filesystem::remove(path);
  std::filesystem::remove(bad_path);
}

TEST(McapStreaming, ReaderGivesMessagesChunkByChunkFromTheSummary) {
  auto w = write_file(Compression::kLz4, 1024, 400);
  const auto path = to_disk(w.bytes, "reader");
  Reader r;
  ASSERT_TRUE(r.open(path).ok());
  EXPECT_TRUE(r.file().has_summary);
  EXPECT_EQ(r.file().statistics.message_count, 400u);
  EXPECT_EQ(r.file().channels.size(), 2u);
  expect_same(all_from_reader(r), w.messages);
  r.rewind();
  expect_same(all_from_reader(r), w.messages);
  std::filesystem::remove(path);
}

TEST(McapStreaming, ReaderScansARecoveredFile) {
  auto w = write_file(Compression::kNone, 1024, 300, /*close=*/false);
  auto cut = w.bytes;
  cut.resize(cut.size() - 10);  // the last chunk is cut: its messages are lost
  const auto path = to_disk(cut, "reader_recovered");
  auto whole = read(cut);
  ASSERT_TRUE(whole.ok()) << whole.error();
  Reader r;
  auto s = r.open(path);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_TRUE(r.file().recovered);
  EXPECT_FALSE(r.file().has_summary);
  EXPECT_EQ(r.file().statistics.message_count, whole->messages.size());
  expect_same(all_from_reader(r), whole->messages);
  std::filesystem::remove(path);
}

TEST(McapStreaming, ReaderOnAMissingFileIsAnError) {
  Reader r;
  const auto s = r.open("/nonexistent/x.mcap");
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message.find("cannot open"), std::string::npos) << s.message;
}

}  // namespace
}  // namespace pomnet::mcap
