// libFuzzer target for edge-uwb's TCP text input: any bytes as a stream,
// cut into lines by the gateway's LineFramer in one piece and again in
// pieces whose sizes come from the input (TCP segments), each line parsed in
// every sixth-field mode. The lines and oversize reports must not depend on
// the segmentation, and the framer's memory stays under its bound.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "pomnet/edge_uwb/parse.hpp"

namespace {

using pomnet::edge_uwb::LineFramer;

// Lines as strings, an oversize report as "\n" (no line contains '\n').
std::vector<std::string> frame(std::string_view stream, std::string_view cuts,
                               std::size_t max_line) {
  std::vector<std::string> out;
  LineFramer framer(max_line);
  auto on_line = [&](std::string_view line) {
    out.emplace_back(line);
    for (auto sixth :
         {pomnet::edge_uwb::SixthField::kVariance, pomnet::edge_uwb::SixthField::kSigma,
          pomnet::edge_uwb::SixthField::kQuality}) {
      (void)pomnet::edge_uwb::parse_line(
          line, {.sixth = sixth, .epoch_offset_ns = 1'700'000'000'000'000'000});
    }
  };
  auto on_oversize = [&] { out.emplace_back("\n"); };
  std::size_t i = 0;
  while (!stream.empty()) {
    std::size_t n = stream.size();
    if (!cuts.empty()) n = static_cast<std::uint8_t>(cuts[i++ % cuts.size()]) % 64 + 1;
    n = std::min(n, stream.size());
    framer.feed(stream.substr(0, n), on_line, on_oversize);
    if (framer.pending_size() > max_line) std::abort();
    stream.remove_prefix(n);
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  // A small bound too, so that short inputs reach the oversize path.
  for (std::size_t max_line : {LineFramer::kDefaultMaxLine, std::size_t{40}}) {
    const auto whole = frame(text, {}, max_line);
    const auto pieces = frame(text, text.substr(0, std::min<std::size_t>(size, 16)), max_line);
    if (whole != pieces) std::abort();
  }
  return 0;
}
