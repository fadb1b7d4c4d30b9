// The points file of pomnet calibrate extrinsics: x,y,z,u,v per line.
#include <cctype>
#include <fstream>
#include <string>
#include <vector>

#include "calibrate.hpp"

namespace pomnet::tools::calibrate {
namespace {

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

// Splits on commas, or on runs of spaces and tabs when there is no comma.
std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> out;
  if (line.find(',') != std::string::npos) {
    std::size_t start = 0;
    for (;;) {
      const auto comma = line.find(',', start);
      out.push_back(trim(line.substr(start, comma - start)));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  } else {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
      const auto start = i;
      while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
      if (i > start) out.push_back(line.substr(start, i - start));
    }
  }
  return out;
}

bool looks_like_header(const std::vector<std::string>& f) {
  for (const auto& s : f)
    if (!s.empty() && (std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_') &&
        !to_double(s).has_value())
      return true;
  return false;
}

}  // namespace

Result<std::vector<PointPair>> read_points_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return Status::error(path.string() + ": cannot open the points file");
  std::vector<PointPair> points;
  std::string raw;
  bool header_allowed = true;
  for (int line = 1; std::getline(in, raw); ++line) {
    if (line == 1 && raw.rfind("\xEF\xBB\xBF", 0) == 0) raw.erase(0, 3);  // UTF-8 BOM
    const auto hash = raw.find('#');
    const std::string text = trim(hash == std::string::npos ? raw : raw.substr(0, hash));
    if (text.empty()) continue;
    const auto f = fields(text);
    const std::string where = path.string() + ":" + std::to_string(line) + ": ";
    if (header_allowed && looks_like_header(f)) {
      header_allowed = false;
      continue;
    }
    header_allowed = false;
    if (f.size() != 5)
      return Status::error(where + "expected 5 values x,y,z,u,v (room metres, image pixels), got " +
                           std::to_string(f.size()) + ": \"" + text + "\"");
    double v[5];
    static const char* const kNames[5] = {"x", "y", "z", "u", "v"};
    for (int i = 0; i < 5; ++i) {
      const auto d = to_double(f[static_cast<std::size_t>(i)]);
      if (!d)
        return Status::error(where + kNames[i] + " is not a number: \"" +
                             f[static_cast<std::size_t>(i)] + "\"");
      v[i] = *d;
    }
    points.push_back({{v[0], v[1], v[2]}, {v[3], v[4]}, line});
  }
  if (in.bad()) return Status::error(path.string() + ": read error");
  return points;
}

}  // namespace pomnet::tools::calibrate
