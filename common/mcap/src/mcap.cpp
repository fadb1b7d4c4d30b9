#include "pomnet/mcap/mcap.hpp"

#include <fcntl.h>
#include <lz4frame.h>
#include <unistd.h>
#include <zstd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <algorithm>
#include <set>

namespace pomnet::mcap {
namespace {

// ---------------------------------------------------------------- encoding

class Out {
 public:
  explicit Out(std::vector<std::uint8_t>& b) : b_(b) {}
  void u8(std::uint8_t v) { b_.push_back(v); }
  void u16(std::uint16_t v) { le(v, 2); }
  void u32(std::uint32_t v) { le(v, 4); }
  void u64(std::uint64_t v) { le(v, 8); }
  void bytes(const void* p, std::size_t n) {
    auto* c = static_cast<const std::uint8_t*>(p);
    b_.insert(b_.end(), c, c + n);
  }
  void str(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    bytes(s.data(), s.size());
  }
  std::size_t size() const { return b_.size(); }
  void patch_u32(std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) b_[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  }
  void patch_u64(std::size_t at, std::uint64_t v) {
    for (int i = 0; i < 8; ++i) b_[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  }
  // Starts a record; end_record() fills its length.
  std::size_t begin_record(Opcode op) {
    u8(static_cast<std::uint8_t>(op));
    const std::size_t at = size();
    u64(0);
    return at;
  }
  void end_record(std::size_t at) { patch_u64(at, size() - at - 8); }

 private:
  void le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) b_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  std::vector<std::uint8_t>& b_;
};

void put_schema(Out& o, const Schema& s) {
  auto r = o.begin_record(Opcode::kSchema);
  o.u16(s.id);
  o.str(s.name);
  o.str(s.encoding);
  o.u32(static_cast<std::uint32_t>(s.data.size()));
  o.bytes(s.data.data(), s.data.size());
  o.end_record(r);
}

void put_channel(Out& o, const Channel& c) {
  auto r = o.begin_record(Opcode::kChannel);
  o.u16(c.id);
  o.u16(c.schema_id);
  o.str(c.topic);
  o.str(c.message_encoding);
  const std::size_t len_at = o.size();
  o.u32(0);
  for (const auto& [k, v] : c.metadata) {
    o.str(k);
    o.str(v);
  }
  o.patch_u32(len_at, static_cast<std::uint32_t>(o.size() - len_at - 4));
  o.end_record(r);
}

// ---------------------------------------------------------------- decoding

class In {
 public:
  In(const std::uint8_t* p, std::size_t n, std::string what) : p_(p), n_(n), what_(std::move(what)) {}
  bool ok() const { return ok_; }
  const std::string& error() const { return error_; }
  std::size_t left() const { return n_ - pos_; }
  std::size_t pos() const { return pos_; }
  std::uint8_t u8() { return static_cast<std::uint8_t>(le(1)); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(le(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(le(4)); }
  std::uint64_t u64() { return le(8); }
  std::string str() {
    const std::uint32_t n = u32();
    return raw(n);
  }
  std::string raw(std::uint64_t n) {
    if (!need(n)) return {};
    std::string s(reinterpret_cast<const char*>(p_ + pos_), n);
    pos_ += n;
    return s;
  }
  const std::uint8_t* view(std::uint64_t n) {
    if (!need(n)) return nullptr;
    auto* v = p_ + pos_;
    pos_ += n;
    return v;
  }
  void fail(const std::string& why) {
    if (ok_) error_ = what_ + ": " + why;
    ok_ = false;
  }

 private:
  bool need(std::uint64_t n) {
    if (!ok_) return false;
    if (n > left()) {
      fail("field of " + std::to_string(n) + " bytes runs past the end of the record (" +
           std::to_string(left()) + " left)");
      return false;
    }
    return true;
  }
  std::uint64_t le(int n) {
    if (!need(static_cast<std::uint64_t>(n))) return 0;
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(p_[pos_ + i]) << (8 * i);
    pos_ += n;
    return v;
  }
  const std::uint8_t* p_;
  std::size_t n_;
  std::size_t pos_ = 0;
  std::string what_;
  bool ok_ = true;
  std::string error_;
};

std::string at(std::uint64_t offset) { return "at byte " + std::to_string(offset); }

Result<Schema> parse_schema(In& in) {
  Schema s;
  s.id = in.u16();
  s.name = in.str();
  s.encoding = in.str();
  s.data = in.raw(in.u32());
  if (!in.ok()) return Status::error(in.error());
  return s;
}

Result<Channel> parse_channel(In& in) {
  Channel c;
  c.id = in.u16();
  c.schema_id = in.u16();
  c.topic = in.str();
  c.message_encoding = in.str();
  const std::uint32_t map_len = in.u32();
  const std::size_t end = in.pos() + map_len;
  if (in.ok() && map_len > in.left()) in.fail("metadata map runs past the record");
  while (in.ok() && in.pos() < end) {
    std::string k = in.str();
    std::string v = in.str();
    c.metadata[k] = v;
  }
  if (!in.ok()) return Status::error(in.error());
  return c;
}

Result<std::map<std::uint16_t, std::uint64_t>> parse_u16_u64_map(In& in) {
  std::map<std::uint16_t, std::uint64_t> m;
  const std::uint32_t len = in.u32();
  if (in.ok() && (len > in.left() || len % 10 != 0)) in.fail("bad map length " + std::to_string(len));
  for (std::uint32_t i = 0; in.ok() && i < len / 10; ++i) {
    const auto k = in.u16();
    m[k] = in.u64();
  }
  if (!in.ok()) return Status::error(in.error());
  return m;
}

}  // namespace

// ---------------------------------------------------------------- utilities

std::string_view compression_name(Compression c) {
  switch (c) {
    case Compression::kZstd: return "zstd";
    case Compression::kLz4: return "lz4";
    case Compression::kNone: break;
  }
  return "";
}

std::optional<Compression> parse_compression(std::string_view name) {
  if (name == "none" || name.empty()) return Compression::kNone;
  if (name == "zstd") return Compression::kZstd;
  if (name == "lz4") return Compression::kLz4;
  return std::nullopt;
}

std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc) {
  static const auto table = [] {
    std::array<std::array<std::uint32_t, 256>, 4> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[0][i] = c;
    }
    for (std::uint32_t i = 0; i < 256; ++i)
      for (int s = 1; s < 4; ++s) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xFF];
    return t;
  }();
  crc = ~crc;
  std::size_t i = 0;
  for (; i + 4 <= size; i += 4) {
    crc ^= static_cast<std::uint32_t>(data[i]) | static_cast<std::uint32_t>(data[i + 1]) << 8 |
           static_cast<std::uint32_t>(data[i + 2]) << 16 | static_cast<std::uint32_t>(data[i + 3]) << 24;
    crc = table[3][crc & 0xFF] ^ table[2][(crc >> 8) & 0xFF] ^ table[1][(crc >> 16) & 0xFF] ^
          table[0][crc >> 24];
  }
  for (; i < size; ++i) crc = table[0][(crc ^ data[i]) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

// ---------------------------------------------------------------- FileSink

FileSink::~FileSink() { (void)close(); }

Status FileSink::open(const std::string& path) {
  (void)close();
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) return Status::error("cannot create " + path + ": " + std::strerror(errno));
  path_ = path;
  size_ = 0;
  return {};
}

Status FileSink::write(const std::uint8_t* data, std::size_t size) {
  if (fd_ < 0) return Status::error("write to a closed file " + path_);
  const std::size_t total = size;
  while (size > 0) {
    const ssize_t n = ::write(fd_, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      // Drop the partial record so that the file ends on a whole one (the
      // writer then ends it with DataEnd and summary, into the freed space).
      if (::ftruncate(fd_, static_cast<off_t>(size_)) == 0) ::lseek(fd_, static_cast<off_t>(size_), SEEK_SET);
      return Status::error("write to " + path_ + " failed: " + std::strerror(err));
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  size_ += total;
  return {};
}

Status FileSink::flush() {
  if (fd_ < 0) return {};
  if (::fdatasync(fd_) != 0 && errno != EINVAL)  // (EINVAL: a pipe or the like, which has nothing to sync)
    return Status::error("fdatasync of " + path_ + " failed: " + std::strerror(errno));
  return {};
}

Status FileSink::close() {
  if (fd_ < 0) return {};
  const int r = ::close(fd_);
  fd_ = -1;
  if (r != 0) return Status::error("closing " + path_ + " failed: " + std::strerror(errno));
  return {};
}

// ---------------------------------------------------------------- Writer

Writer::Writer(Sink& sink, WriterOptions options) : sink_(sink), options_(std::move(options)) {
  std::vector<std::uint8_t> b;
  Out o(b);
  o.bytes(kMagic, sizeof kMagic);
  auto r = o.begin_record(Opcode::kHeader);
  o.str(options_.profile);
  o.str(options_.library);
  o.end_record(r);
  status_ = emit(b);
}

Status Writer::emit(const std::vector<std::uint8_t>& bytes) {
  Status s = sink_.write(bytes.data(), bytes.size());
  if (!s.ok()) {
    if (status_.ok()) status_ = s;
    return s;
  }
  data_crc_ = crc32(bytes.data(), bytes.size(), data_crc_);
  offset_ += bytes.size();
  return {};
}

std::uint16_t Writer::add_schema(Schema schema) {
  schema.id = static_cast<std::uint16_t>(schemas_.size() + 1);
  schemas_.push_back(std::move(schema));
  schema_written_.push_back(false);
  ++stats_.schema_count;
  return schemas_.back().id;
}

std::uint16_t Writer::add_channel(Channel channel) {
  channel.id = static_cast<std::uint16_t>(channels_.size() + 1);
  channels_.push_back(std::move(channel));
  channel_written_.push_back(false);
  ++stats_.channel_count;
  return channels_.back().id;
}

Status Writer::write_schema_and_channel_records(std::uint16_t channel_id) {
  // Outside chunks, in the data section, so that recovery finds them before
  // the chunk that uses them.
  std::vector<std::uint8_t> b;
  Out o(b);
  const Channel& c = channels_[channel_id - 1];
  if (c.schema_id != 0 && !schema_written_[c.schema_id - 1]) {
    put_schema(o, schemas_[c.schema_id - 1]);
    schema_written_[c.schema_id - 1] = true;
  }
  put_channel(o, c);
  channel_written_[channel_id - 1] = true;
  return emit(b);
}

Status Writer::write(const Message& m) {
  return write(m.channel_id, m.sequence, m.log_time, m.publish_time,
               reinterpret_cast<const std::uint8_t*>(m.data.data()), m.data.size());
}

Status Writer::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                     std::uint64_t publish_time, const std::uint8_t* data, std::size_t size) {
  if (closed_) return Status::error("mcap write after close");
  if (!status_.ok()) return status_;
  if (channel_id == 0 || channel_id > channels_.size())
    return Status::error("mcap write: unknown channel id " + std::to_string(channel_id));
  const Channel& c = channels_[channel_id - 1];
  if (c.schema_id > schemas_.size())
    return Status::error("mcap channel " + c.topic + ": unknown schema id " + std::to_string(c.schema_id));
  if (!channel_written_[channel_id - 1]) {
    // The chunk so far must precede the new channel record? No: records in
    // the data section may come in any order as long as a channel precedes
    // the chunks using it. Flush the open chunk first so that holds.
    if (auto s = flush_chunk(); !s.ok()) return s;
    if (auto s = write_schema_and_channel_records(channel_id); !s.ok()) return s;
  }
  Out o(chunk_);
  const std::uint64_t offset_in_chunk = chunk_.size();
  o.u8(static_cast<std::uint8_t>(Opcode::kMessage));
  o.u64(2 + 4 + 8 + 8 + size);
  o.u16(channel_id);
  o.u32(sequence);
  o.u64(log_time);
  o.u64(publish_time);
  o.bytes(data, size);
  if (!chunk_has_messages_) {
    chunk_start_ = chunk_end_ = log_time;
    chunk_has_messages_ = true;
  }
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  chunk_index_entries_[channel_id].emplace_back(log_time, offset_in_chunk);
  ++chunk_message_count_;
  if (chunk_.size() >= options_.chunk_size) return flush_chunk();
  if (options_.chunk_duration_ns > 0 && chunk_end_ - chunk_start_ >= options_.chunk_duration_ns) {
    if (auto s = flush_chunk(); !s.ok()) return s;
    return status_ = sink_.flush();
  }
  return {};
}

Status Writer::flush_chunk_older_than_duration(std::uint64_t now) {
  if (closed_ || !chunk_has_messages_ || options_.chunk_duration_ns == 0) return status_;
  if (now < chunk_start_ || now - chunk_start_ < options_.chunk_duration_ns) return status_;
  if (auto s = flush_chunk(); !s.ok()) return s;
  return status_ = sink_.flush();
}

Status Writer::flush_chunk() {
  if (!status_.ok()) return status_;
  if (chunk_.empty()) return {};
  std::vector<std::uint8_t> compressed;
  const std::uint8_t* payload = chunk_.data();
  std::size_t payload_size = chunk_.size();
  if (options_.compression == Compression::kZstd) {
    compressed.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n =
        ZSTD_compress(compressed.data(), compressed.size(), chunk_.data(), chunk_.size(), options_.zstd_level);
    if (ZSTD_isError(n)) return status_ = Status::error(std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
    compressed.resize(n);
    payload = compressed.data();
    payload_size = n;
  } else if (options_.compression == Compression::kLz4) {
    LZ4F_preferences_t prefs{};
    prefs.frameInfo.contentSize = chunk_.size();
    compressed.resize(LZ4F_compressFrameBound(chunk_.size(), &prefs));
    const std::size_t n = LZ4F_compressFrame(compressed.data(), compressed.size(), chunk_.data(), chunk_.size(), &prefs);
    if (LZ4F_isError(n)) return status_ = Status::error(std::string("lz4 compression failed: ") + LZ4F_getErrorName(n));
    compressed.resize(n);
    payload = compressed.data();
    payload_size = n;
  }
  std::vector<std::uint8_t> b;
  b.reserve(payload_size + 64);
  Out o(b);
  ChunkIndex idx;
  idx.message_start_time = chunk_start_;
  idx.message_end_time = chunk_end_;
  idx.chunk_start_offset = offset_;
  idx.compression = std::string(compression_name(options_.compression));
  idx.compressed_size = payload_size;
  idx.uncompressed_size = chunk_.size();
  auto r = o.begin_record(Opcode::kChunk);
  o.u64(chunk_start_);
  o.u64(chunk_end_);
  o.u64(chunk_.size());
  o.u32(crc32(chunk_.data(), chunk_.size()));
  o.str(idx.compression);
  o.u64(payload_size);
  o.bytes(payload, payload_size);
  o.end_record(r);
  idx.chunk_length = b.size();
  const std::uint64_t index_start = offset_ + b.size();
  for (const auto& [channel, entries] : chunk_index_entries_) {
    idx.message_index_offsets[channel] = offset_ + b.size();
    auto mr = o.begin_record(Opcode::kMessageIndex);
    o.u16(channel);
    o.u32(static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      o.u64(t);
      o.u64(off);
    }
    o.end_record(mr);
  }
  idx.message_index_length = offset_ + b.size() - index_start;
  chunk_.clear();
  chunk_has_messages_ = false;
  const std::uint64_t n_messages = chunk_message_count_;
  chunk_message_count_ = 0;
  if (auto s = emit(b); !s.ok()) {  // the chunk's messages are lost, not counted
    chunk_index_entries_.clear();
    return s;
  }
  if (stats_.message_count == 0) {
    stats_.message_start_time = idx.message_start_time;
    stats_.message_end_time = idx.message_end_time;
  }
  stats_.message_count += n_messages;
  stats_.message_start_time = std::min(stats_.message_start_time, idx.message_start_time);
  stats_.message_end_time = std::max(stats_.message_end_time, idx.message_end_time);
  for (const auto& [channel, entries] : chunk_index_entries_) stats_.channel_message_counts[channel] += entries.size();
  chunk_index_entries_.clear();
  chunk_indexes_.push_back(std::move(idx));
  ++stats_.chunk_count;
  if (auto s = sink_.flush(); !s.ok()) return status_ = s;
  return {};
}

Status Writer::close() {
  if (closed_) return status_;
  closed_ = true;
  Status first = status_;
  if (first.ok()) first = flush_chunk();
  // After a failed write the sink is probably full or broken; still try to
  // end the file (DataEnd + empty summary is small) so that it stays a valid
  // MCAP up to its last complete chunk.
  if (!first.ok()) status_ = Status::ok_status();
  std::vector<std::uint8_t> b;
  Out o(b);
  auto r = o.begin_record(Opcode::kDataEnd);
  o.u32(data_crc_);
  o.end_record(r);
  const std::uint64_t summary_start = offset_ + b.size();
  struct Group {
    Opcode op;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](Opcode op, auto&& fill) {
    const std::uint64_t start = offset_ + b.size();
    fill();
    const std::uint64_t len = offset_ + b.size() - start;
    if (len > 0) groups.push_back({op, start, len});
  };
  group(Opcode::kSchema, [&] {
    for (const auto& s : schemas_) put_schema(o, s);
  });
  group(Opcode::kChannel, [&] {
    for (const auto& c : channels_) put_channel(o, c);
  });
  group(Opcode::kStatistics, [&] {
    auto sr = o.begin_record(Opcode::kStatistics);
    o.u64(stats_.message_count);
    o.u16(stats_.schema_count);
    o.u32(stats_.channel_count);
    o.u32(stats_.attachment_count);
    o.u32(stats_.metadata_count);
    o.u32(stats_.chunk_count);
    o.u64(stats_.message_start_time);
    o.u64(stats_.message_end_time);
    o.u32(static_cast<std::uint32_t>(stats_.channel_message_counts.size() * 10));
    for (const auto& [k, v] : stats_.channel_message_counts) {
      o.u16(k);
      o.u64(v);
    }
    o.end_record(sr);
  });
  group(Opcode::kChunkIndex, [&] {
    for (const auto& c : chunk_indexes_) {
      auto cr = o.begin_record(Opcode::kChunkIndex);
      o.u64(c.message_start_time);
      o.u64(c.message_end_time);
      o.u64(c.chunk_start_offset);
      o.u64(c.chunk_length);
      o.u32(static_cast<std::uint32_t>(c.message_index_offsets.size() * 10));
      for (const auto& [k, v] : c.message_index_offsets) {
        o.u16(k);
        o.u64(v);
      }
      o.u64(c.message_index_length);
      o.str(c.compression);
      o.u64(c.compressed_size);
      o.u64(c.uncompressed_size);
      o.end_record(cr);
    }
  });
  const std::uint64_t summary_offset_start = offset_ + b.size();
  for (const auto& g : groups) {
    auto gr = o.begin_record(Opcode::kSummaryOffset);
    o.u8(static_cast<std::uint8_t>(g.op));
    o.u64(g.start);
    o.u64(g.length);
    o.end_record(gr);
  }
  const std::size_t summary_begin_in_b = static_cast<std::size_t>(summary_start - offset_);
  o.u8(static_cast<std::uint8_t>(Opcode::kFooter));
  o.u64(8 + 8 + 4);
  o.u64(summary_start);
  o.u64(summary_offset_start);
  // The summary CRC covers the summary, the summary offsets and the footer up
  // to (not including) the CRC field itself.
  const std::uint32_t summary_crc = crc32(b.data() + summary_begin_in_b, b.size() - summary_begin_in_b);
  o.u32(summary_crc);
  o.bytes(kMagic, sizeof kMagic);
  Status s = sink_.write(b.data(), b.size());
  if (s.ok()) {
    offset_ += b.size();
    s = sink_.flush();
  }
  if (!first.ok()) {
    status_ = first;
    if (!s.ok()) status_.message += "; the file could not be ended either (" + s.message + ")";
    return status_;
  }
  status_ = s;
  return status_;
}

// ---------------------------------------------------------------- reading

namespace {

// Random access to the file's bytes: memory, or a file read with pread(2)
// into one reusable buffer (so that a reader holds one record at a time).
class Source {
 public:
  virtual ~Source() = default;
  virtual std::uint64_t size() const = 0;
  // n bytes at offset (offset + n <= size()); valid until the next call.
  virtual Result<const std::uint8_t*> get(std::uint64_t offset, std::uint64_t n) = 0;
};

class MemorySource final : public Source {
 public:
  MemorySource(const std::uint8_t* d, std::size_t n) : d_(d), n_(n) {}
  std::uint64_t size() const override { return n_; }
  Result<const std::uint8_t*> get(std::uint64_t offset, std::uint64_t n) override {
    if (offset > n_ || n > n_ - offset)
      return Status::error(std::to_string(n) + " bytes " + at(offset) + " are past the end (" +
                           std::to_string(n_) + " bytes)");
    return d_ + offset;
  }

 private:
  const std::uint8_t* d_;
  std::size_t n_;
};

class FileSource final : public Source {
 public:
  ~FileSource() override {
    if (fd_ >= 0) ::close(fd_);
  }
  Status open(const std::string& path) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) return Status::error("cannot open " + path + ": " + std::strerror(errno));
    const off_t end = ::lseek(fd_, 0, SEEK_END);
    if (end < 0) return Status::error("cannot read " + path + ": " + std::strerror(errno));
    size_ = static_cast<std::uint64_t>(end);
    return {};
  }
  std::uint64_t size() const override { return size_; }
  Result<const std::uint8_t*> get(std::uint64_t offset, std::uint64_t n) override {
    if (n > (std::uint64_t{1} << 34)) return Status::error("implausible record of " + std::to_string(n) + " bytes");
    buffer_.resize(n);
    std::uint64_t done = 0;
    while (done < n) {
      const ssize_t r = ::pread(fd_, buffer_.data() + done, n - done, static_cast<off_t>(offset + done));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) return Status::error("read " + at(offset + done) + " failed: " + (r < 0 ? std::strerror(errno) : "end of file"));
      done += static_cast<std::uint64_t>(r);
    }
    return buffer_.data();
  }
  // Big buffers are given back after a use so that memory stays bounded.
  void trim() {
    if (buffer_.capacity() > (64u << 20)) std::vector<std::uint8_t>().swap(buffer_);
  }

 private:
  int fd_ = -1;
  std::uint64_t size_ = 0;
  std::vector<std::uint8_t> buffer_;
};

struct RecordView {
  Opcode op;
  std::uint64_t offset;  // of the opcode
  const std::uint8_t* body;
  std::uint64_t length;
};

std::string opcode_hex(std::uint8_t op) {
  char h[3];
  std::snprintf(h, sizeof h, "%02x", op);
  return h;
}

// The record at `pos` in [0, limit); nullopt with a reason when it does not
// fit. With crc, the record's bytes are added to it.
std::optional<RecordView> record_at(Source& src, std::uint64_t limit, std::uint64_t pos, std::string& why,
                                    std::uint32_t* crc = nullptr) {
  if (pos + 9 > limit) {
    why = "record header " + at(pos) + " cut off (file is " + std::to_string(src.size()) + " bytes)";
    return std::nullopt;
  }
  auto head = src.get(pos, 9);
  if (!head) {
    why = head.error();
    return std::nullopt;
  }
  const std::uint8_t op = (*head)[0];
  std::uint64_t len = 0;
  for (int i = 0; i < 8; ++i) len |= static_cast<std::uint64_t>((*head)[1 + i]) << (8 * i);
  if (crc) *crc = crc32(*head, 9, *crc);
  if (len > limit - pos - 9) {
    why = "record (opcode 0x" + opcode_hex(op) + ") " + at(pos) + " claims " + std::to_string(len) + " bytes, only " +
          std::to_string(limit - pos - 9) + " remain";
    return std::nullopt;
  }
  auto body = src.get(pos + 9, len);
  if (!body) {
    why = body.error();
    return std::nullopt;
  }
  if (crc) *crc = crc32(*body, len, *crc);
  return RecordView{static_cast<Opcode>(op), pos, *body, len};
}

// Record at `pos` inside an in-memory buffer (a decompressed chunk).
std::optional<RecordView> record_in(const std::uint8_t* d, std::size_t size, std::uint64_t pos, std::string& why) {
  MemorySource m(d, size);
  return record_at(m, size, pos, why);
}

// The output buffer grows with what the codec really produces (at most
// `expected` + 1 bytes, to see a chunk that gives more than its header says),
// so that a header claiming gigabytes for a few compressed bytes costs
// nothing: a file from elsewhere cannot make the reader allocate more than
// its chunks decompress to.
std::size_t grown_size(std::size_t have, std::uint64_t expected, std::size_t compressed) {
  const std::uint64_t want = std::max<std::uint64_t>(
      {std::uint64_t{have} * 2, std::uint64_t{compressed} * 4, std::uint64_t{1} << 16});
  return static_cast<std::size_t>(std::min<std::uint64_t>(want, expected + 1));
}

Status decompress(const std::string& compression, const std::uint8_t* src, std::size_t n, std::uint64_t expected,
                  std::vector<std::uint8_t>& out, std::uint64_t offset) {
  if (expected > (std::uint64_t{1} << 34))
    return Status::error("chunk " + at(offset) + ": implausible uncompressed size " + std::to_string(expected));
  if (compression.empty()) {
    if (n != expected)
      return Status::error("chunk " + at(offset) + ": uncompressed chunk of " + std::to_string(n) +
                           " bytes, header says " + std::to_string(expected));
    out.assign(src, src + n);
    return {};
  }
  std::size_t produced = 0;
  std::string err;
  if (compression == "zstd") {
    ZSTD_DCtx* ctx = ZSTD_createDCtx();
    if (ctx == nullptr) return Status::error("zstd: cannot create a context");
    ZSTD_inBuffer in{src, n, 0};
    std::size_t last = 1;  // ZSTD_decompressStream's last hint (0: a frame ended)
    for (;;) {
      if (produced == out.size()) {
        if (out.size() > expected) break;  // more than the header says
        out.resize(grown_size(out.size(), expected, n));
      }
      ZSTD_outBuffer o{out.data(), out.size(), produced};
      const std::size_t in_before = in.pos;
      last = ZSTD_decompressStream(ctx, &o, &in);
      const bool progress = in.pos != in_before || o.pos != produced;
      produced = o.pos;
      if (ZSTD_isError(last)) {
        err = ZSTD_getErrorName(last);
        break;
      }
      if (in.pos == in.size && (last == 0 || produced < out.size())) break;
      if (!progress && produced < out.size()) break;
    }
    ZSTD_freeDCtx(ctx);
    if (err.empty() && last != 0 && produced <= expected) err = "truncated frame";
    if (!err.empty()) return Status::error("chunk " + at(offset) + ": zstd: " + err);
    if (produced != expected)
      return Status::error("chunk " + at(offset) + ": zstd gave " +
                           (produced > expected ? "more than " : "") + std::to_string(produced) +
                           " bytes, header says " + std::to_string(expected));
    out.resize(produced);
    return {};
  }
  if (compression == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION)))
      return Status::error("lz4: cannot create a context");
    std::size_t in_pos = 0;
    while (in_pos < n) {
      if (produced == out.size()) {
        if (out.size() > expected) break;  // more than the header says
        out.resize(grown_size(out.size(), expected, n));
      }
      std::size_t src_size = n - in_pos, dst_size = out.size() - produced;
      const std::size_t r =
          LZ4F_decompress(ctx, out.data() + produced, &dst_size, src + in_pos, &src_size, nullptr);
      if (LZ4F_isError(r)) {
        err = LZ4F_getErrorName(r);
        break;
      }
      in_pos += src_size;
      produced += dst_size;
      if (r == 0) break;
      if (src_size == 0 && dst_size == 0) {
        err = "no progress (output larger than the header says?)";
        break;
      }
    }
    LZ4F_freeDecompressionContext(ctx);
    if (!err.empty()) return Status::error("chunk " + at(offset) + ": lz4: " + err);
    if (produced != expected)
      return Status::error("chunk " + at(offset) + ": lz4 gave " +
                           (produced > expected ? "more than " : "") + std::to_string(produced) +
                           " bytes, header says " + std::to_string(expected));
    out.resize(produced);
    return {};
  }
  return Status::error("chunk " + at(offset) + ": unsupported compression \"" + compression + "\"");
}

struct ChunkInfo {
  std::uint64_t start = 0, end = 0, uncompressed_size = 0;
  std::uint32_t crc = 0;
  std::string compression;
  std::uint64_t compressed_size = 0;
};

Result<MessageView> parse_message(const RecordView& rec, const std::string& where) {
  if (rec.length < 22) return Status::error(where + ": message record too short");
  In m(rec.body, rec.length, where);
  MessageView v;
  v.channel_id = m.u16();
  v.sequence = m.u32();
  v.log_time = m.u64();
  v.publish_time = m.u64();
  v.size = m.left();
  v.data = m.view(v.size);
  return v;
}

// Parses a chunk record, checks its CRC, and hands each message to on_message
// (schemas and channels inside the chunk go into `file`). `records` is the
// caller's buffer for the decompressed chunk.
Status read_chunk(const RecordView& r, File& file, const MessageCallback* on_message, ChunkInfo& info,
                  std::vector<std::uint8_t>& records) {
  In in(r.body, r.length, "chunk " + at(r.offset));
  info.start = in.u64();
  info.end = in.u64();
  info.uncompressed_size = in.u64();
  info.crc = in.u32();
  info.compression = in.str();
  info.compressed_size = in.u64();
  const std::uint8_t* payload = in.view(info.compressed_size);
  if (!in.ok()) return Status::error(in.error());
  if (auto s = decompress(info.compression, payload, info.compressed_size, info.uncompressed_size, records, r.offset);
      !s.ok())
    return s;
  if (info.crc != 0) {
    const std::uint32_t got = crc32(records.data(), records.size());
    if (got != info.crc) {
      char buf[96];
      std::snprintf(buf, sizeof buf, ": CRC mismatch (stored %08x, computed %08x)", info.crc, got);
      return Status::error("chunk " + at(r.offset) + buf);
    }
  }
  std::uint64_t pos = 0;
  std::string why;
  while (pos < records.size()) {
    auto rec = record_in(records.data(), records.size(), pos, why);
    if (!rec) return Status::error("inside chunk " + at(r.offset) + ": " + why);
    const auto where = [&] { return "record " + at(pos) + " of chunk " + at(r.offset); };
    if (rec->op == Opcode::kMessage) {
      if (on_message) {
        auto msg = parse_message(*rec, where());
        if (!msg) return msg.status();
        if (!file.channels.count(msg->channel_id))
          return Status::error(where() + ": message on unknown channel " + std::to_string(msg->channel_id));
        if (auto s = (*on_message)(*msg); !s.ok()) return s;
      }
    } else if (rec->op == Opcode::kSchema) {
      In s(rec->body, rec->length, where());
      auto schema = parse_schema(s);
      if (!schema) return schema.status();
      file.schemas[schema->id] = *schema;
    } else if (rec->op == Opcode::kChannel) {
      In s(rec->body, rec->length, where());
      auto ch = parse_channel(s);
      if (!ch) return ch.status();
      file.channels[ch->id] = *ch;
    }
    pos = rec->offset + 9 + rec->length;
  }
  return {};
}

void count(Statistics& s, std::uint16_t channel, std::uint64_t log_time) {
  if (s.message_count == 0) s.message_start_time = s.message_end_time = log_time;
  ++s.message_count;
  s.message_start_time = std::min(s.message_start_time, log_time);
  s.message_end_time = std::max(s.message_end_time, log_time);
  ++s.channel_message_counts[channel];
}

constexpr std::size_t kFooterRecord = 1 + 8 + 20;

struct Footer {
  bool complete = false;
  std::uint64_t at = 0, summary_start = 0, summary_offset_start = 0;
  std::uint32_t summary_crc = 0;
};

Result<Footer> read_footer(Source& src) {
  const std::uint64_t size = src.size();
  auto head = src.get(0, std::min<std::uint64_t>(size, 8));
  if (!head) return head.status();
  if (size < 8 || std::memcmp(*head, kMagic, 8) != 0)
    return Status::error("not an MCAP file: the first 8 bytes are not the MCAP magic");
  Footer f;
  if (size < 8 + kFooterRecord + 8) return f;
  f.at = size - 8 - kFooterRecord;
  auto tail = src.get(f.at, kFooterRecord + 8);
  if (!tail) return tail.status();
  const std::uint8_t* t = *tail;
  f.complete = std::memcmp(t + kFooterRecord, kMagic, 8) == 0 && t[0] == static_cast<std::uint8_t>(Opcode::kFooter);
  if (!f.complete) return f;
  In in(t + 9, 20, "footer " + at(f.at));
  f.summary_start = in.u64();
  f.summary_offset_start = in.u64();
  f.summary_crc = in.u32();
  if (f.summary_start > f.at || f.summary_offset_start > f.at)
    return Status::error("footer " + at(f.at) + ": summary offset " + std::to_string(f.summary_start) +
                         " points past the footer");
  if (f.summary_start != 0 && f.summary_offset_start != 0 &&
      f.summary_offset_start < f.summary_start)
    return Status::error("footer " + at(f.at) + ": summary offsets start " +
                         std::to_string(f.summary_offset_start) + ", before the summary (" +
                         std::to_string(f.summary_start) + ")");
  return f;
}

// Parses (and CRC-checks) the summary section into `file`.
Status read_summary(Source& src, const Footer& footer, File& file, bool& have_stats) {
  have_stats = false;
  if (footer.summary_start == 0) return {};
  const std::uint64_t n = footer.at + 9 + 16 - footer.summary_start;
  auto got_bytes = src.get(footer.summary_start, n);
  if (!got_bytes) return got_bytes.status();
  std::vector<std::uint8_t> summary(*got_bytes, *got_bytes + n);
  if (footer.summary_crc != 0) {
    const std::uint32_t got = crc32(summary.data(), summary.size());
    if (got != footer.summary_crc) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "summary CRC mismatch (stored %08x, computed %08x)", footer.summary_crc, got);
      return Status::error(std::string(buf) + " in the summary starting " + at(footer.summary_start));
    }
  }
  const std::uint64_t base = footer.summary_start;
  const std::uint64_t end = (footer.summary_offset_start != 0 ? footer.summary_offset_start : footer.at) - base;
  std::uint64_t p = 0;
  std::string why;
  while (p < end) {
    auto r = record_in(summary.data(), end, p, why);
    if (!r) return Status::error("summary: " + why);
    const std::string where = "summary record " + at(base + p);
    In in(r->body, r->length, where);
    if (r->op == Opcode::kSchema) {
      auto s = parse_schema(in);
      if (!s) return s.status();
      file.schemas[s->id] = *s;
    } else if (r->op == Opcode::kChannel) {
      auto c = parse_channel(in);
      if (!c) return c.status();
      file.channels[c->id] = *c;
    } else if (r->op == Opcode::kStatistics) {
      Statistics& s = file.statistics;
      s.message_count = in.u64();
      s.schema_count = in.u16();
      s.channel_count = in.u32();
      s.attachment_count = in.u32();
      s.metadata_count = in.u32();
      s.chunk_count = in.u32();
      s.message_start_time = in.u64();
      s.message_end_time = in.u64();
      auto m = parse_u16_u64_map(in);
      if (!m) return m.status();
      s.channel_message_counts = *m;
      have_stats = true;
    } else if (r->op == Opcode::kChunkIndex) {
      ChunkIndex c;
      c.message_start_time = in.u64();
      c.message_end_time = in.u64();
      c.chunk_start_offset = in.u64();
      c.chunk_length = in.u64();
      auto m = parse_u16_u64_map(in);
      if (!m) return m.status();
      c.message_index_offsets = *m;
      c.message_index_length = in.u64();
      c.compression = in.str();
      c.compressed_size = in.u64();
      c.uncompressed_size = in.u64();
      if (!in.ok()) return Status::error(in.error());
      bool is_chunk = c.chunk_length >= 9 && c.chunk_length <= footer.summary_start &&
                      c.chunk_start_offset <= footer.summary_start - c.chunk_length;
      if (is_chunk) {
        auto op = src.get(c.chunk_start_offset, 1);
        is_chunk = op && (*op)[0] == static_cast<std::uint8_t>(Opcode::kChunk);
      }
      if (!is_chunk)
        return Status::error(where + ": chunk index points " + at(c.chunk_start_offset) + ", where there is no chunk");
      file.chunk_indexes.push_back(c);
    }
    if (!in.ok()) return Status::error(in.error());
    p = r->offset + 9 + r->length;
  }
  file.has_summary = true;
  return {};
}

Status read_header(Source& src, File& file) {
  std::string why;
  auto r = record_at(src, src.size(), 8, why);
  if (!r) return Status::error("MCAP file has no Header record: " + why);
  if (r->op != Opcode::kHeader) return Status::error("the first record is not a Header " + at(8));
  In h(r->body, r->length, "header");
  file.header.profile = h.str();
  file.header.library = h.str();
  if (!h.ok()) return Status::error(h.error());
  return {};
}

// The whole-file read: validates the data section record by record (chunk
// CRCs, data CRC, summary vs data), one record in memory at a time when the
// source is a file. Messages go to on_message (may be null).
Result<File> scan(Source& src, const ReadOptions& options, const MessageCallback* on_message) {
  File file;
  file.file_size = src.size();
  auto footer = read_footer(src);
  if (!footer) return footer.status();
  const bool complete = footer->complete;
  if (!complete && !options.allow_recovery)
    return Status::error("MCAP file of " + std::to_string(src.size()) + " bytes has no footer: truncated");
  bool have_stats = false;
  if (complete) {
    if (auto s = read_summary(src, *footer, file, have_stats); !s.ok()) return s;
    file.chunk_indexes.clear();  // rebuilt from the scan below
    file.has_summary = false;
  }
  const std::uint64_t limit = complete ? footer->at : src.size();
  std::uint64_t pos = 8;
  std::string why;
  bool first = true;
  bool data_end = false;
  Statistics computed;
  std::uint64_t last_good = 8;
  std::uint32_t crc = crc32(kMagic, 8);
  std::vector<std::uint8_t> records;
  File summary_file = file;  // schemas/channels/statistics of the summary
  while (true) {
    if (complete && pos >= footer->at) break;
    const std::uint32_t crc_before = crc;
    auto r = record_at(src, limit, pos, why, &crc);
    if (!r) {
      if (complete) return Status::error(why);
      file.recovered = true;
      file.recovery_note = "no footer (truncated file); read up to " + at(last_good) + " of " +
                           std::to_string(src.size()) + ": " + why;
      break;
    }
    if (first) {
      if (r->op != Opcode::kHeader) return Status::error("the first record is not a Header " + at(pos));
      In h(r->body, r->length, "header");
      file.header.profile = h.str();
      file.header.library = h.str();
      if (!h.ok()) return Status::error(h.error());
      first = false;
    } else if (r->op == Opcode::kDataEnd) {
      In e(r->body, r->length, "data end " + at(pos));
      const std::uint32_t stored = e.u32();
      if (!e.ok()) return Status::error(e.error());
      if (stored != 0 && stored != crc_before) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "data section CRC mismatch (stored %08x, computed %08x)", stored, crc_before);
        return Status::error(buf);
      }
      data_end = true;
      break;
    } else if (r->op == Opcode::kChunk) {
      ChunkInfo info;
      Statistics in_chunk;
      const MessageCallback counting = [&](const MessageView& m) -> Status {
        count(in_chunk, m.channel_id, m.log_time);
        return on_message ? (*on_message)(m) : Status{};
      };
      // On recovery the chunk's messages are delivered only once it is whole.
      if (auto s = read_chunk(*r, file, &counting, info, records); !s.ok()) {
        if (complete) return s;
        file.recovered = true;
        file.recovery_note = "no footer (truncated file); stopped " + at(pos) + ": " + s.message;
        break;
      }
      if (records.capacity() > (64u << 20)) std::vector<std::uint8_t>().swap(records);
      file.chunk_compressed_bytes += info.compressed_size;
      file.chunk_uncompressed_bytes += info.uncompressed_size;
      ++file.chunk_compressions[info.compression.empty() ? "none" : info.compression];
      ChunkIndex ci;
      ci.message_start_time = info.start;
      ci.message_end_time = info.end;
      ci.chunk_start_offset = pos;
      ci.chunk_length = 9 + r->length;
      ci.compression = info.compression;
      ci.compressed_size = info.compressed_size;
      ci.uncompressed_size = info.uncompressed_size;
      file.chunk_indexes.push_back(ci);
      ++computed.chunk_count;
      if (in_chunk.message_count > 0) {
        if (computed.message_count == 0) {
          computed.message_start_time = in_chunk.message_start_time;
          computed.message_end_time = in_chunk.message_end_time;
        }
        computed.message_count += in_chunk.message_count;
        computed.message_start_time = std::min(computed.message_start_time, in_chunk.message_start_time);
        computed.message_end_time = std::max(computed.message_end_time, in_chunk.message_end_time);
        for (const auto& [ch, n] : in_chunk.channel_message_counts) computed.channel_message_counts[ch] += n;
      }
    } else if (r->op == Opcode::kSchema || r->op == Opcode::kChannel) {
      In s(r->body, r->length, std::string(r->op == Opcode::kSchema ? "schema" : "channel") + " record " + at(pos));
      if (r->op == Opcode::kSchema) {
        auto sc = parse_schema(s);
        if (!sc) return sc.status();
        file.schemas[sc->id] = *sc;
      } else {
        auto ch = parse_channel(s);
        if (!ch) return ch.status();
        file.channels[ch->id] = *ch;
      }
    } else if (r->op == Opcode::kMessage) {
      auto msg = parse_message(*r, "message " + at(pos));
      if (!msg) return msg.status();
      count(computed, msg->channel_id, msg->log_time);
      if (on_message)
        if (auto s = (*on_message)(*msg); !s.ok()) return s;
    } else if (r->op == Opcode::kFooter || r->op == Opcode::kHeader) {
      return Status::error("unexpected " + std::string(r->op == Opcode::kFooter ? "Footer" : "Header") +
                           " record in the data section " + at(pos));
    }
    // Message index, attachments, metadata and unknown opcodes are skipped.
    pos = r->offset + 9 + r->length;
    last_good = pos;
  }
  if (first) return Status::error("MCAP file has no Header record");
  if (complete && !data_end) return Status::error("MCAP file has a footer but no DataEnd record");
  if (!complete && !file.recovered) {
    file.recovered = true;
    file.recovery_note = "no footer (truncated file)";
  }
  if (complete && footer->summary_start != 0) {
    if (have_stats && summary_file.statistics.message_count != computed.message_count)
      return Status::error("summary statistics count " + std::to_string(summary_file.statistics.message_count) +
                           " messages, the data section holds " + std::to_string(computed.message_count));
    // The summary's chunk indexes (with message index offsets) win.
    File s;
    bool st = false;
    if (auto status = read_summary(src, *footer, s, st); !status.ok()) return status;
    file.chunk_indexes = std::move(s.chunk_indexes);
    file.statistics = have_stats ? summary_file.statistics : computed;
    file.has_summary = true;
  } else {
    file.statistics = computed;
    file.statistics.schema_count = static_cast<std::uint16_t>(file.schemas.size());
    file.statistics.channel_count = static_cast<std::uint32_t>(file.channels.size());
  }
  return file;
}

}  // namespace

Result<File> read(const std::uint8_t* d, std::size_t size, const ReadOptions& options) {
  MemorySource src(d, size);
  std::vector<Message> messages;
  const MessageCallback keep = [&](const MessageView& m) -> Status {
    messages.push_back(to_message(m));
    return {};
  };
  auto file = scan(src, options, options.messages ? &keep : nullptr);
  if (!file) return file;
  file->messages = std::move(messages);
  return file;
}

Result<File> read_file(const std::string& path, const ReadOptions& options) {
  FileSource src;
  if (auto s = src.open(path); !s.ok()) return s;
  std::vector<Message> messages;
  const MessageCallback keep = [&](const MessageView& m) -> Status {
    messages.push_back(to_message(m));
    return {};
  };
  auto file = scan(src, options, options.messages ? &keep : nullptr);
  if (!file) return Status::error(path + ": " + file.error());
  file->messages = std::move(messages);
  return file;
}

Result<File> scan_file(const std::string& path, const MessageCallback& on_message, const ReadOptions& options) {
  FileSource src;
  if (auto s = src.open(path); !s.ok()) return s;
  auto file = scan(src, options, on_message ? &on_message : nullptr);
  if (!file) return Status::error(path + ": " + file.error());
  return file;
}

Message to_message(const MessageView& m) {
  Message out;
  out.channel_id = m.channel_id;
  out.sequence = m.sequence;
  out.log_time = m.log_time;
  out.publish_time = m.publish_time;
  out.data.assign(reinterpret_cast<const char*>(m.data), m.size);
  return out;
}

// ---------------------------------------------------------------- Reader

struct Reader::Impl {
  FileSource src;
  std::string path;
  std::vector<std::uint8_t> records;
  std::vector<Message> chunk;  // the current chunk's messages, log-time order
  std::size_t next_in_chunk = 0;
  std::size_t next_chunk = 0;
  std::vector<const ChunkIndex*> order;  // chunks by start time
};

Reader::Reader() : impl_(std::make_unique<Impl>()) {}
Reader::~Reader() = default;
Reader::Reader(Reader&&) noexcept = default;
Reader& Reader::operator=(Reader&&) noexcept = default;

Status Reader::open(const std::string& path, const ReadOptions& options) {
  impl_ = std::make_unique<Impl>();
  impl_->path = path;
  if (auto s = impl_->src.open(path); !s.ok()) return s;
  auto fail = [&](const Status& s) { return Status::error(path + ": " + s.message); };
  auto footer = read_footer(impl_->src);
  if (!footer) return fail(footer.status());
  file_ = File{};
  file_.file_size = impl_->src.size();
  bool have_stats = false;
  if (footer->complete && footer->summary_start != 0) {
    if (auto s = read_header(impl_->src, file_); !s.ok()) return fail(s);
    if (auto s = read_summary(impl_->src, *footer, file_, have_stats); !s.ok()) return fail(s);
    for (const auto& c : file_.chunk_indexes) {
      file_.chunk_compressed_bytes += c.compressed_size;
      file_.chunk_uncompressed_bytes += c.uncompressed_size;
      ++file_.chunk_compressions[c.compression.empty() ? "none" : c.compression];
    }
  }
  if (!file_.has_summary || !have_stats) {
    // No summary (a killed recorder): scan chunk by chunk for schemas,
    // channels, chunks and statistics, keeping no message.
    auto scanned = scan(impl_->src, options, nullptr);
    if (!scanned) return fail(scanned.status());
    file_ = std::move(*scanned);
  }
  rewind();
  return {};
}

void Reader::rewind() {
  impl_->order.clear();
  for (const auto& c : file_.chunk_indexes) impl_->order.push_back(&c);
  std::stable_sort(impl_->order.begin(), impl_->order.end(), [](const ChunkIndex* a, const ChunkIndex* b) {
    return a->message_start_time < b->message_start_time;
  });
  impl_->chunk.clear();
  impl_->next_in_chunk = 0;
  impl_->next_chunk = 0;
}

void Reader::seek(std::uint64_t log_time) {
  rewind();
  auto& o = impl_->order;
  o.erase(std::remove_if(o.begin(), o.end(), [&](const ChunkIndex* c) { return c->message_end_time < log_time; }),
          o.end());
}

Result<bool> Reader::next(Message& out) {
  auto& m = *impl_;
  while (m.next_in_chunk >= m.chunk.size()) {
    if (m.next_chunk >= m.order.size()) return false;
    const ChunkIndex& c = *m.order[m.next_chunk++];
    m.chunk.clear();
    m.next_in_chunk = 0;
    std::string why;
    auto r = record_at(m.src, c.chunk_start_offset + c.chunk_length, c.chunk_start_offset, why);
    if (!r || r->op != Opcode::kChunk) return Status::error(m.path + ": chunk " + at(c.chunk_start_offset) + ": " + why);
    ChunkInfo info;
    const MessageCallback keep = [&](const MessageView& v) -> Status {
      m.chunk.push_back(to_message(v));
      return {};
    };
    if (auto s = read_chunk(*r, file_, &keep, info, m.records); !s.ok()) return Status::error(m.path + ": " + s.message);
    if (m.records.capacity() > (64u << 20)) std::vector<std::uint8_t>().swap(m.records);
    m.src.trim();
    std::stable_sort(m.chunk.begin(), m.chunk.end(),
                     [](const Message& a, const Message& b) { return a.log_time < b.log_time; });
  }
  out = std::move(m.chunk[m.next_in_chunk++]);
  return true;
}

}  // namespace pomnet::mcap
