// libFuzzer target for the reference POM program's .pom files: any text
// parsed; what parses must be written back and read back equal (write_pom's
// promise; checked for rooms up to 100,000 rectangles, as writing every
// rectangle of a bigger one costs seconds under the sanitizers), and its
// file-name formats expanded.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "pomnet/pom_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto pom = pomnet::parse_pom(text, "fuzz.pom");
  if (!pom) return 0;
  if (static_cast<long long>(pom->nb_cameras) * pom->nb_locations > 100'000) return 0;
  const std::string written = pomnet::write_pom(*pom);
  auto again = pomnet::parse_pom(written, "written.pom");
  if (!again || !(*again == *pom)) {
    std::fprintf(stderr, "write_pom's text does not read back equal: %s\n%s\n",
                 again ? "different" : again.error().c_str(), written.c_str());
    std::abort();
  }
  for (const std::string* f : {&pom->input_view_format, &pom->result_view_format,
                               &pom->result_format, &pom->convergence_view_format}) {
    if (pomnet::check_pom_format(*f).ok()) (void)pomnet::format_pom_name(*f, 3, 1'000'000, 7);
  }
  return 0;
}
