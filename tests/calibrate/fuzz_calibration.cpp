// libFuzzer target for calibration files of other tools (pomnet import
// --calibration): any bytes as one OpenCV FileStorage file (YAML, XML or
// JSON, told apart by their content as cv::FileStorage does), and, when the
// input holds a line "--8<--", as the Wildtrack pair intr_<cam>.xml (before
// it) + extr_<cam>.xml (after it).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "calibration_file.hpp"

namespace {

const std::filesystem::path& work_dir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() /
             ("pomnet-fuzz-calibration-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

std::string put(const std::string& name, std::string_view bytes) {
  const auto path = (work_dir() / name).string();
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  (void)pomnet::tools::read_calibration({put("calibration.yml", text)});
  constexpr std::string_view kCut = "\n--8<--\n";
  if (const auto cut = text.find(kCut); cut != std::string_view::npos) {
    (void)pomnet::tools::read_calibration({put("intr_C1.xml", text.substr(0, cut)),
                                           put("extr_C1.xml", text.substr(cut + kCut.size()))});
  }
  return 0;
}
