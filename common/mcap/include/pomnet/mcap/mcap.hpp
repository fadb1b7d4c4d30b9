#pragma once
// A pure MCAP (https://mcap.dev/spec, major version 0) writer and reader.
// Standard library + libzstd + liblz4 only; no clocks, no logging, no
// exceptions: every failure is a Status naming what and where (byte offset).
//
// File layout written:
//   Magic, Header, Schema*, Channel*, (Chunk, MessageIndex*)*, DataEnd,
//   summary [Schema*, Channel*, Statistics, ChunkIndex*],
//   SummaryOffset* (one per group), Footer, Magic.
// Schemas and channels are also written into the data section (before the
// first chunk that uses them) so that a file cut short (a killed recorder)
// can be recovered by scanning the data section up to its last complete
// chunk.
//
//   mcap::BufferSink sink;               // or mcap::FileSink
//   mcap::Writer w(sink, options);
//   auto sid = w.add_schema(mcap::Schema{0, "pomnet::Silhouette", "omgidl", idl_text});
//   auto cid = w.add_channel(mcap::Channel{0, sid, "pomnet/silhouettes", "cdr", {{"qos", "sensor"}}});
//   w.write(cid, sequence, log_time_ns, publish_time_ns, bytes, size);
//   w.close();
//   auto file = mcap::read(sink.data());   // validates CRCs and lengths
//
// Reading a file without holding it in memory:
//   mcap::scan_file(path, [](const mcap::MessageView& m) { ...; return Status{}; });
//       validates the whole file record by record, one chunk in memory;
//   mcap::Reader r; r.open(path);  r.next(message) ...
//       summary only (or a chunk-by-chunk scan of a recovered file), then
//       messages one decompressed chunk at a time, chunks by start time.

#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pomnet/status.hpp"

namespace pomnet::mcap {

inline constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};

enum class Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

enum class Compression { kNone, kZstd, kLz4 };
// "" / "zstd" / "lz4", the strings of the Chunk record.
std::string_view compression_name(Compression c);
// Parses "none", "zstd" or "lz4" (the command-line spelling; "" is none).
std::optional<Compression> parse_compression(std::string_view name);

// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320), as MCAP uses.
std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc = 0);

struct Header {
  std::string profile;
  std::string library;
};

struct Schema {
  std::uint16_t id = 0;  // assigned by Writer::add_schema (ids start at 1)
  std::string name;
  std::string encoding;
  std::string data;
};

struct Channel {
  std::uint16_t id = 0;  // assigned by Writer::add_channel
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;
  std::map<std::string, std::string> metadata;
};

struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;      // ns
  std::uint64_t publish_time = 0;  // ns
  std::string data;                // payload bytes (e.g. CDR)
};

struct ChunkIndex {
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::uint64_t chunk_start_offset = 0;
  std::uint64_t chunk_length = 0;  // whole Chunk record, opcode and length included
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;
  std::uint64_t message_index_length = 0;
  std::string compression;
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
};

struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

// Where the writer's bytes go.
class Sink {
 public:
  virtual ~Sink() = default;
  virtual Status write(const std::uint8_t* data, std::size_t size) = 0;
  virtual Status flush() = 0;
};

class BufferSink final : public Sink {
 public:
  Status write(const std::uint8_t* data, std::size_t size) override {
    data_.insert(data_.end(), data, data + size);
    return {};
  }
  Status flush() override { return {}; }
  const std::vector<std::uint8_t>& data() const { return data_; }

 private:
  std::vector<std::uint8_t> data_;
};

// A file, written with write(2) so that errors (ENOSPC) are seen at once and
// a killed writer leaves every complete chunk on disk. A failed write is cut
// back (ftruncate) to the end of the last whole write. flush() is
// fdatasync(2): what was written survives a power cut too.
class FileSink final : public Sink {
 public:
  FileSink() = default;
  ~FileSink() override;
  FileSink(const FileSink&) = delete;
  FileSink& operator=(const FileSink&) = delete;
  Status open(const std::string& path);
  Status write(const std::uint8_t* data, std::size_t size) override;
  Status flush() override;
  Status close();
  const std::string& path() const { return path_; }

 private:
  int fd_ = -1;
  std::string path_;
  std::uint64_t size_ = 0;  // bytes of whole writes so far
};

struct WriterOptions {
  Compression compression = Compression::kZstd;
  std::size_t chunk_size = 4u << 20;  // uncompressed bytes per chunk, at least
  // A chunk is also written out once its messages span this much log time
  // (0: no limit), and the sink flushed after it, so that a writer killed
  // (or a machine losing power) loses at most about this much.
  std::uint64_t chunk_duration_ns = 0;
  int zstd_level = 3;
  std::string profile;  // Header.profile ("" : no well-known profile)
  std::string library = "pomnet-mcap";
};

class Writer {
 public:
  // Writes the magic and Header at once; the first error is kept in status().
  Writer(Sink& sink, WriterOptions options = {});
  ~Writer() = default;  // does not close(): call close() to write the summary
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Returns the new id (1, 2, ...).
  std::uint16_t add_schema(Schema schema);
  std::uint16_t add_channel(Channel channel);
  // Appends one message to the current chunk; writes the chunk out when it
  // reaches chunk_size. An unknown channel id is an error.
  Status write(const Message& message);
  Status write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
               std::uint64_t publish_time, const std::uint8_t* data, std::size_t size);
  // Writes the open chunk (if any) now.
  Status flush_chunk();
  // Writes the open chunk when its first message is chunk_duration_ns or
  // more of log time before `now` (for a caller whose input went quiet).
  Status flush_chunk_older_than_duration(std::uint64_t now);
  // Flushes the last chunk, writes DataEnd, summary, summary offsets, footer
  // and magic. Idempotent. After an earlier write error it still tries to end
  // the file so that it stays readable.
  Status close();

  bool closed() const { return closed_; }
  const Status& status() const { return status_; }
  std::uint64_t bytes_written() const { return offset_; }  // file bytes so far
  // Messages in chunks written out, plus those in the open chunk.
  std::uint64_t message_count() const { return stats_.message_count + chunk_message_count_; }
  // Messages in chunks written out (what a reader will find).
  std::uint64_t messages_on_disk() const { return stats_.message_count; }
  const Statistics& statistics() const { return stats_; }

 private:
  Status emit(const std::vector<std::uint8_t>& bytes);
  Status write_schema_and_channel_records(std::uint16_t channel_id);

  Sink& sink_;
  WriterOptions options_;
  Status status_;
  bool closed_ = false;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;  // running CRC of the data section
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<bool> schema_written_, channel_written_;
  // Open chunk.
  std::vector<std::uint8_t> chunk_;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  bool chunk_has_messages_ = false;
  std::uint64_t chunk_message_count_ = 0;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_entries_;
  std::vector<ChunkIndex> chunk_indexes_;
  Statistics stats_;
};

struct ReadOptions {
  bool messages = true;      // decode and return every message
  bool allow_recovery = true;  // a file without summary/footer: scan chunks
};

struct File {
  Header header;
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  std::vector<Message> messages;  // file order (chunk order), when asked for
  std::vector<ChunkIndex> chunk_indexes;  // summary's, or rebuilt on recovery
  Statistics statistics;                  // summary's, or computed on recovery
  bool has_summary = false;               // footer and summary present and valid
  bool recovered = false;                 // read by scanning an incomplete file
  std::string recovery_note;              // why, and where the scan stopped
  std::uint64_t file_size = 0;
  std::uint64_t chunk_compressed_bytes = 0;
  std::uint64_t chunk_uncompressed_bytes = 0;
  std::map<std::string, std::uint64_t> chunk_compressions;  // compression -> chunk count
};

// A message as the reader sees it: data points into the reader's buffer and
// is valid only during the callback.
struct MessageView {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;
  std::uint64_t publish_time = 0;
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
};
Message to_message(const MessageView& m);
// A non-ok Status ends the scan with that error.
using MessageCallback = std::function<Status(const MessageView&)>;

// Reads and validates a whole file in memory: magic, record lengths, chunk
// CRCs, data-section CRC, summary CRC, summary vs data. A file without a
// complete footer (truncated) is recovered up to its last complete chunk
// when allow_recovery; corruption inside a complete file is an error.
Result<File> read(const std::uint8_t* data, std::size_t size, const ReadOptions& options = {});
inline Result<File> read(const std::vector<std::uint8_t>& bytes, const ReadOptions& options = {}) {
  return read(bytes.data(), bytes.size(), options);
}
Result<File> read_file(const std::string& path, const ReadOptions& options = {});

// The same validation as read_file, reading the file with pread(2) one record
// (one chunk) at a time: memory stays bounded by the largest chunk whatever
// the file size. Every message goes to on_message in file order (of a
// recovered file: only those of whole chunks); the File returned has no
// messages. options.messages is ignored.
Result<File> scan_file(const std::string& path, const MessageCallback& on_message, const ReadOptions& options = {});

// Pull reader for playback. open() reads the header and summary only (a file
// without summary is scanned once, chunk by chunk, keeping no message);
// next() then decompresses one chunk at a time, chunks in order of their
// start time and each chunk's messages in log-time order (stable). Messages
// outside chunks (pomnet never writes them) are not seen by next().
class Reader {
 public:
  Reader();
  ~Reader();
  Reader(Reader&&) noexcept;
  Reader& operator=(Reader&&) noexcept;
  Status open(const std::string& path, const ReadOptions& options = {});
  // Schemas, channels, chunk indexes, statistics, state; no messages.
  const File& file() const { return file_; }
  // The next message; false at the end. Errors name the file and offset.
  Result<bool> next(Message& out);
  // Back to the first message.
  void rewind();
  // Rewinds, then skips every chunk that ends before log_time (the caller
  // still drops the earlier messages of the first chunk it gets).
  void seek(std::uint64_t log_time);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  File file_;
};

}  // namespace pomnet::mcap
