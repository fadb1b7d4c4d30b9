// pomnet info FILE: what an MCAP recording holds, like `ros2 bag info`.
#include <cstdio>
#include <ctime>
#include <map>
#include <string>
#include <vector>

#include "pomnet/mcap/mcap.hpp"
#include "pomnet/options/options.hpp"
#include "pomnet/tools/commands.hpp"

namespace pomnet::tools {
namespace {

constexpr const char* kDescription =
    "Prints duration, start and end, per channel the topic, type, room, message\n"
    "count, rate and size; file size and compression; whether the file is complete\n"
    "(summary present) or was recovered (no summary: a killed recorder). Validates\n"
    "CRCs and record lengths; a corrupt file gives a clear error and exit 1.\n"
    "The file is read chunk by chunk: memory stays bounded whatever its size.";

std::string utc(std::uint64_t ns) {
  const std::time_t t = static_cast<std::time_t>(ns / 1'000'000'000ull);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", &tm);
  char out[96];
  std::snprintf(out, sizeof out, "%s.%03u UTC (%llu ns)", buf, static_cast<unsigned>((ns / 1'000'000) % 1000),
                static_cast<unsigned long long>(ns));
  return out;
}

std::string size_text(double bytes) {
  char buf[32];
  if (bytes >= 1e9) std::snprintf(buf, sizeof buf, "%.2f GB", bytes / 1e9);
  else if (bytes >= 1e6) std::snprintf(buf, sizeof buf, "%.2f MB", bytes / 1e6);
  else if (bytes >= 1e3) std::snprintf(buf, sizeof buf, "%.2f kB", bytes / 1e3);
  else std::snprintf(buf, sizeof buf, "%.0f B", bytes);
  return buf;
}

int info_one(const std::string& path) {
  // Streamed: one chunk in memory at a time, whatever the file size.
  std::map<std::uint16_t, std::uint64_t> bytes;
  auto file = mcap::scan_file(path, [&bytes](const mcap::MessageView& m) {
    bytes[m.channel_id] += m.size;
    return Status{};
  });
  if (!file) {
    std::fprintf(stderr, "pomnet info: %s\n", file.error().c_str());
    return 1;
  }
  const auto& f = *file;
  const auto& st = f.statistics;
  const double duration = st.message_count > 0 ? (st.message_end_time - st.message_start_time) * 1e-9 : 0.0;
  std::printf("Files:             %s\n", path.c_str());
  std::printf("Size:              %s (%llu bytes)\n", size_text(static_cast<double>(f.file_size)).c_str(),
              static_cast<unsigned long long>(f.file_size));
  std::printf("State:             %s\n", f.has_summary ? "complete (summary present)"
                                                        : ("recovered: " + f.recovery_note).c_str());
  std::printf("Library:           %s\n", f.header.library.c_str());
  std::printf("Duration:          %.3f s\n", duration);
  if (st.message_count > 0) {
    std::printf("Start:             %s\n", utc(st.message_start_time).c_str());
    std::printf("End:               %s\n", utc(st.message_end_time).c_str());
  }
  std::printf("Messages:          %llu\n", static_cast<unsigned long long>(st.message_count));
  std::string comp;
  for (const auto& [name, n] : f.chunk_compressions) comp += (comp.empty() ? "" : ", ") + name + " x" + std::to_string(n);
  std::printf("Chunks:            %zu (%s); %s compressed, %s uncompressed\n", f.chunk_indexes.size(),
              comp.empty() ? "none" : comp.c_str(), size_text(static_cast<double>(f.chunk_compressed_bytes)).c_str(),
              size_text(static_cast<double>(f.chunk_uncompressed_bytes)).c_str());
  std::printf("Channels:          %zu\n", f.channels.size());
  std::printf("  %-4s %-22s %-22s %-12s %10s %10s %12s\n", "id", "topic", "type", "room", "messages", "rate Hz",
              "bytes");
  for (const auto& [id, ch] : f.channels) {
    const auto it = st.channel_message_counts.find(id);
    const std::uint64_t n = it == st.channel_message_counts.end() ? 0 : it->second;
    const auto sit = f.schemas.find(ch.schema_id);
    const std::string type = sit == f.schemas.end() ? "(no schema)" : sit->second.name;
    const auto room = ch.metadata.find("room");
    std::printf("  %-4u %-22s %-22s %-12s %10llu %10.2f %12s\n", static_cast<unsigned>(id), ch.topic.c_str(),
                type.c_str(), room == ch.metadata.end() || room->second.empty() ? "-" : room->second.c_str(),
                static_cast<unsigned long long>(n), duration > 0 ? static_cast<double>(n) / duration : 0.0,
                size_text(static_cast<double>(bytes[id])).c_str());
  }
  return 0;
}

}  // namespace

int run_info(int argc, char** argv) {
  std::vector<std::string> files;
  CLI::App app{kDescription, "pomnet info"};
  options::setup(app, "FILE.mcap...");
  app.add_option("files", files, "MCAP recordings")->option_text("FILE.mcap...");
  if (const auto code = options::parse(app, argc, argv)) return *code;
  if (files.empty()) {
    std::fprintf(stderr, "pomnet info: no file given (see pomnet info --help)\n");
    return kExitUsage;
  }
  int rc = kExitOk;
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (i > 0) std::printf("\n");
    if (info_one(files[i]) != 0) rc = kExitRuntime;
  }
  return rc;
}

}  // namespace pomnet::tools
