// libFuzzer target for the pomnet RLE decoder (built by clang++ with
// -fsanitize=fuzzer,address,undefined from common/rle/src/rle.cpp; see
// tests/rle/CMakeLists.txt).
//
// Input: 4 size bytes, then the encoded mask.
//   data[0] % 97 = width, data[1] % 97 = height,
//   data[2] % 97 = resized width, data[3] % 97 = resized height.
// Checks: the decoders never touch memory outside their buffers (ASan), the
// full and the resized decoder accept and reject the same inputs with the same
// message, every accepted mask re-encodes (each mode) and decodes to itself,
// and the resized decode equals nearest-neighbour sampling of the full decode.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string>
#include <vector>

#include "pomnet/rle.hpp"

namespace {

void check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz_decode: check failed: %s\n", what);
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pomnet::rle;
  if (size < 4) return 0;
  const int w = data[0] % 97;
  const int h = data[1] % 97;
  const int dw = w == 0 ? 0 : data[2] % 97;
  const int dh = h == 0 ? 0 : data[3] % 97;
  const std::span<const std::uint8_t> bytes(data + 4, size - 4);

  // Exactly sized heap buffers, so ASan sees any stray write.
  std::vector<std::uint8_t> full(static_cast<std::size_t>(w) * h);
  const pomnet::Status s = decode_mask(bytes, w, h, full.data(), w);
  std::vector<std::uint8_t> small(static_cast<std::size_t>(dw) * dh);
  const pomnet::Status r = decode_mask_resized(bytes, w, h, dw, dh, small.data(), dw, 255);
  check(s.ok() == r.ok(), "full and resized decoders agree on validity");
  check(s.message == r.message, "full and resized decoders give the same message");
  if (!s.ok()) {
    check(s.message.find("byte offset") != std::string::npos, "errors name a byte offset");
    return 0;
  }
  for (const std::uint8_t px : full) check(px == 0 || px == 1, "decoded pixels are 0 or 1");

  for (const Mode mode : {Mode::plain_runs, Mode::row_relative, Mode::automatic}) {
    const std::vector<std::uint8_t> again = encode_mask(full.data(), w, h, w, mode);
    std::vector<std::uint8_t> back(full.size());
    check(decode_mask(again, w, h, back.data(), w).ok(), "re-encoded mask decodes");
    check(back == full, "re-encoded mask decodes to the same mask");
  }

  for (int y = 0; y < dh; ++y) {
    const int sy = static_cast<int>(static_cast<std::int64_t>(y) * h / dh);
    for (int x = 0; x < dw; ++x) {
      const int sx = static_cast<int>(static_cast<std::int64_t>(x) * w / dw);
      const std::uint8_t expected = full[static_cast<std::size_t>(sy) * w + sx] != 0 ? 255 : 0;
      check(small[static_cast<std::size_t>(y) * dw + x] == expected,
            "resized decode is nearest-neighbour sampling of the full decode");
    }
  }
  return 0;
}
