// libFuzzer target for the edge-uwb packet and line parsers: any bytes, as a
// packet in both byte orders and as a text line in each sixth-field mode.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "pomnet/edge_uwb/parse.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pomnet::edge_uwb;
  const std::span<const std::uint8_t> bytes(data, size);
  (void)parse_packet(bytes);
  (void)parse_packet(bytes, {.byte_order = ByteOrder::kLittleEndian, .epoch_offset_ns = INT64_MAX});
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  for (auto sixth : {SixthField::kVariance, SixthField::kSigma, SixthField::kQuality}) {
    (void)parse_line(text, {.sixth = sixth, .epoch_offset_ns = INT64_MIN});
  }
  return 0;
}
