// libFuzzer target for the MCAP reader (files users bring from elsewhere):
// any bytes read in memory (with and without messages, with and without
// recovery), then as a file through the bounded-memory scan and the playback
// Reader (open, next to the end, seek, rewind).
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "pomnet/mcap/mcap.hpp"

namespace {

// One in-memory file for the whole run, named by its /proc/self/fd path.
const std::string& memfd_path(int& fd) {
  static int f = ::memfd_create("fuzz-mcap", 0);
  static const std::string path = "/proc/self/fd/" + std::to_string(f);
  fd = f;
  return path;
}

void pull(pomnet::mcap::Reader& reader) {
  pomnet::mcap::Message m;
  for (int i = 0; i < 100'000; ++i) {
    auto more = reader.next(m);
    if (!more || !*more) return;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pomnet::mcap;
  (void)read(data, size);
  (void)read(data, size, {.messages = false, .allow_recovery = true});
  (void)read(data, size, {.messages = true, .allow_recovery = false});

  int fd = -1;
  const std::string& path = memfd_path(fd);
  if (fd < 0 || ::ftruncate(fd, 0) != 0) return 0;
  if (size > 0 && ::pwrite(fd, data, size, 0) != static_cast<ssize_t>(size)) return 0;
  std::uint64_t bytes = 0;
  (void)scan_file(path, [&](const MessageView& m) {
    bytes += m.size;
    return pomnet::Status{};
  });
  Reader reader;
  if (reader.open(path).ok()) {
    pull(reader);
    reader.seek(reader.file().statistics.message_end_time / 2);
    pull(reader);
    reader.rewind();
    pull(reader);
  }
  return 0;
}
