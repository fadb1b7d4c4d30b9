#include "pomnet/pom_file.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

namespace pomnet {
namespace {

constexpr long long kMaxRectangles = 10'000'000;  // cameras x locations of a ROOM

bool is_separator(char c) { return c == ' ' || c == '\t' || c == ',' || c == '\r'; }

struct Token {
  std::string text;
  bool quoted = false;
};

// Splits one line into tokens the way the original reader does (spaces, tabs
// and commas separate; "..." quotes). Stops at a token starting with '#'.
Status tokenize(std::string_view line, std::vector<Token>& out) {
  out.clear();
  std::size_t i = 0;
  while (true) {
    while (i < line.size() && is_separator(line[i])) ++i;
    if (i >= line.size()) return Status::ok_status();
    if (line[i] == '#') return Status::ok_status();
    Token t;
    if (line[i] == '"') {
      t.quoted = true;
      ++i;
      const std::size_t end = line.find('"', i);
      if (end == std::string_view::npos) return Status::error("unterminated quoted string");
      t.text = std::string(line.substr(i, end - i));
      i = end + 1;
    } else {
      const std::size_t start = i;
      while (i < line.size() && !is_separator(line[i])) ++i;
      t.text = std::string(line.substr(start, i - start));
    }
    out.push_back(std::move(t));
  }
}

Result<int> parse_int(const std::string& s, std::string_view what) {
  int v = 0;
  const char* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, v);
  if (ec != std::errc() || p != end) {
    return Status::error(std::string(what) + ": expected an integer, got '" + s + "'");
  }
  return v;
}

Result<double> parse_double(const std::string& s, std::string_view what) {
  if (s.empty()) return Status::error(std::string(what) + ": expected a number");
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)) {
    return Status::error(std::string(what) + ": expected a finite number, got '" + s + "'");
  }
  return v;
}

class Parser {
 public:
  explicit Parser(std::string_view file) : file_(file) {}

  Status error(int line, const std::string& message) const {
    return Status::error(std::string(file_) + ":" + std::to_string(line) + ": " + message);
  }

  Status parse_line(int line, const std::vector<Token>& tok, PomFile& pom) {
    const std::string& key = tok[0].text;
    auto need = [&](std::size_t n, const char* usage) -> Status {
      if (tok.size() < n + 1) return error(line, key + ": missing parameter (usage: " + usage + ")");
      if (tok.size() > n + 1) {
        return error(line, key + ": unexpected '" + tok[n + 1].text + "' (usage: " + usage + ")");
      }
      return Status::ok_status();
    };
    auto get_int = [&](std::size_t i, std::string_view what, int& out) -> Status {
      auto r = parse_int(tok[i].text, what);
      if (!r) return error(line, key + " " + r.error());
      out = *r;
      return Status::ok_status();
    };
    auto get_double = [&](std::size_t i, std::string_view what, double& out) -> Status {
      auto r = parse_double(tok[i].text, what);
      if (!r) return error(line, key + " " + r.error());
      out = *r;
      return Status::ok_status();
    };
    auto set_format = [&](std::string& field) -> Status {
      if (Status s = need(1, (key + " <format>").c_str()); !s) return s;
      if (Status s = check_pom_format(tok[1].text); !s) return error(line, key + ": " + s.message);
      field = tok[1].text;
      return Status::ok_status();
    };

    if (key == "ROOM") {
      const char* usage = "ROOM <view width> <view height> <cameras> <locations>";
      if (Status s = need(4, usage); !s) return s;
      if (pom.has_room()) return error(line, "ROOM: room already defined at line " + std::to_string(room_line_));
      int v[4];
      const char* names[4] = {"view width", "view height", "number of cameras", "number of locations"};
      for (int i = 0; i < 4; ++i) {
        if (Status s = get_int(static_cast<std::size_t>(i) + 1, names[i], v[i]); !s) return s;
        if (v[i] <= 0) return error(line, std::string("ROOM: ") + names[i] + " must be positive, got " + std::to_string(v[i]));
      }
      // Rectangles not given are "not visible", so ROOM alone allocates every
      // one (16 bytes each): the bound keeps a few bytes of file from asking
      // for gigabytes (pomnet's own rooms, at most 1e6 cells, fit with 10
      // cameras; the reference files have 1e3..1e5).
      if (static_cast<long long>(v[2]) * v[3] > kMaxRectangles) {
        return error(line, "ROOM: " + std::to_string(v[2]) + " cameras x " + std::to_string(v[3]) +
                               " locations is more than " + std::to_string(kMaxRectangles) +
                               " rectangles");
      }
      pom.view_width = v[0];
      pom.view_height = v[1];
      pom.nb_cameras = v[2];
      pom.nb_locations = v[3];
      pom.rectangles.assign(static_cast<std::size_t>(v[2]),
                            std::vector<PomRect>(static_cast<std::size_t>(v[3]), PomRect::not_visible()));
      room_line_ = line;
      return Status::ok_status();
    }
    if (key == "RECTANGLE") {
      if (!pom.has_room()) return error(line, "RECTANGLE before ROOM: define the room first");
      if (tok.size() < 4) {
        return error(line, "RECTANGLE: missing parameter (usage: RECTANGLE <camera> <location> "
                           "<xmin> <ymin> <xmax> <ymax> | notvisible)");
      }
      int cam = 0, loc = 0;
      if (Status s = get_int(1, "camera", cam); !s) return s;
      if (cam < 0 || cam >= pom.nb_cameras) {
        return error(line, "RECTANGLE: camera " + std::to_string(cam) + " out of range [0, " +
                               std::to_string(pom.nb_cameras) + ")");
      }
      if (Status s = get_int(2, "location", loc); !s) return s;
      if (loc < 0 || loc >= pom.nb_locations) {
        return error(line, "RECTANGLE: location " + std::to_string(loc) + " out of range [0, " +
                               std::to_string(pom.nb_locations) + ")");
      }
      PomRect r = PomRect::not_visible();
      if (tok[3].text == "notvisible") {
        if (tok.size() > 4) return error(line, "RECTANGLE: unexpected '" + tok[4].text + "' after notvisible");
      } else {
        if (Status s = need(6, "RECTANGLE <camera> <location> <xmin> <ymin> <xmax> <ymax> | notvisible"); !s) {
          return s;
        }
        if (Status s = get_int(3, "xmin", r.xmin); !s) return s;
        if (Status s = get_int(4, "ymin", r.ymin); !s) return s;
        if (Status s = get_int(5, "xmax", r.xmax); !s) return s;
        if (Status s = get_int(6, "ymax", r.ymax); !s) return s;
        if (r.xmin < 0 || r.ymin < 0 || r.xmax >= pom.view_width || r.ymax >= pom.view_height) {
          return error(line, "RECTANGLE: rectangle out of the " + std::to_string(pom.view_width) + "x" +
                                 std::to_string(pom.view_height) + " view");
        }
        if (r.xmax < r.xmin || r.ymax < r.ymin) {
          return error(line, "RECTANGLE: empty rectangle (xmax < xmin or ymax < ymin); use notvisible");
        }
      }
      pom.rectangles[static_cast<std::size_t>(cam)][static_cast<std::size_t>(loc)] = r;
      return Status::ok_status();
    }
    if (key == "PRIOR" || key == "SIGMA_IMAGE_DENSITY" || key == "SMOOTHING_COEFFICIENT" ||
        key == "ERROR_MAX" || key == "PROBA_IGNORED") {
      if (Status s = need(1, (key + " <number>").c_str()); !s) return s;
      double v = 0;
      if (Status s = get_double(1, "value", v); !s) return s;
      if (key == "PRIOR") {
        if (!(v > 0 && v < 1)) return error(line, "PRIOR must be in (0, 1), got " + tok[1].text);
        pom.prior = v;
      } else if (key == "SIGMA_IMAGE_DENSITY") {
        if (!(v > 0)) return error(line, "SIGMA_IMAGE_DENSITY must be positive, got " + tok[1].text);
        pom.sigma_image_density = v;
      } else if (key == "SMOOTHING_COEFFICIENT") {
        if (!(v >= 0 && v < 1)) return error(line, "SMOOTHING_COEFFICIENT must be in [0, 1), got " + tok[1].text);
        pom.smoothing_coefficient = v;
      } else if (key == "ERROR_MAX") {
        if (!(v >= 0)) return error(line, "ERROR_MAX must not be negative, got " + tok[1].text);
        pom.error_max = v;
      } else {
        pom.proba_ignored = v;
      }
      return Status::ok_status();
    }
    if (key == "MAX_NB_SOLVER_ITERATIONS" || key == "NB_STABLE_ERROR_FOR_CONVERGENCE") {
      if (Status s = need(1, (key + " <integer>").c_str()); !s) return s;
      int v = 0;
      if (Status s = get_int(1, "value", v); !s) return s;
      if (v < 1) return error(line, key + " must be at least 1, got " + tok[1].text);
      (key == "MAX_NB_SOLVER_ITERATIONS" ? pom.max_nb_solver_iterations
                                         : pom.nb_stable_error_for_convergence) = v;
      return Status::ok_status();
    }
    if (key == "INPUT_VIEW_FORMAT") return set_format(pom.input_view_format);
    if (key == "RESULT_VIEW_FORMAT") return set_format(pom.result_view_format);
    if (key == "RESULT_FORMAT") return set_format(pom.result_format);
    if (key == "CONVERGENCE_VIEW_FORMAT") return set_format(pom.convergence_view_format);
    if (key == "PROCESS") {
      if (Status s = need(2, "PROCESS <first frame> <number of frames>"); !s) return s;
      if (!pom.has_room()) return error(line, "PROCESS before ROOM: define the room first");
      PomProcess p;
      if (Status s = get_int(1, "first frame", p.first_frame); !s) return s;
      if (Status s = get_int(2, "number of frames", p.nb_frames); !s) return s;
      if (p.nb_frames < 0) return error(line, "PROCESS: negative number of frames");
      pom.processes.push_back(p);
      return Status::ok_status();
    }
    return error(line, "unknown keyword '" + key + "'");
  }

 private:
  std::string_view file_;
  int room_line_ = 0;
};

// Shortest decimal text that reads back as the same double.
std::string number_text(double v) {
  char buf[64];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string format_text(const std::string& f) {
  bool plain = !f.empty() && f.front() != '#';
  for (char c : f) {
    if (is_separator(c) || c == '"') plain = false;
  }
  return plain ? f : "\"" + f + "\"";
}

}  // namespace

Status check_pom_format(std::string_view format) {
  for (std::size_t i = 0; i < format.size(); ++i) {
    if (format[i] != '%') continue;
    if (i + 1 >= format.size()) return Status::error("format '" + std::string(format) + "' ends with '%'");
    const char t = format[i + 1];
    if (t != 'c' && t != 'f' && t != 'i') {
      return Status::error("unknown format type '%" + std::string(1, t) + "' in '" + std::string(format) +
                           "' (only %c camera, %f frame, %i iteration)");
    }
    ++i;
  }
  if (format.find('"') != std::string_view::npos) {
    return Status::error("format '" + std::string(format) + "' contains a double quote");
  }
  return Status::ok_status();
}

Result<std::string> format_pom_name(std::string_view format, int camera, int frame, int iteration) {
  if (Status s = check_pom_format(format); !s) return s;
  std::string out;
  out.reserve(format.size() + 16);
  for (std::size_t i = 0; i < format.size(); ++i) {
    if (format[i] != '%') {
      out.push_back(format[i]);
      continue;
    }
    const char t = format[++i];
    out += std::to_string(t == 'c' ? camera : t == 'f' ? frame : iteration);
  }
  return out;
}

Result<PomFile> parse_pom(std::string_view text, std::string_view file_name) {
  PomFile pom;
  Parser parser(file_name);
  std::vector<Token> tokens;
  int line_number = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    if (line.find('\0') != std::string_view::npos) return parser.error(line_number, "NUL byte in line");
    if (Status s = tokenize(line, tokens); !s) return parser.error(line_number, s.message);
    if (tokens.empty()) continue;
    if (tokens[0].quoted) return parser.error(line_number, "a line must start with a keyword, not a quoted string");
    if (Status s = parser.parse_line(line_number, tokens, pom); !s) return s;
  }
  return pom;
}

Result<PomFile> read_pom_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::error(path + ": cannot open for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return Status::error(path + ": read error");
  return parse_pom(ss.str(), path);
}

std::string write_pom(const PomFile& pom) {
  std::string out;
  out += "# Probabilistic Occupancy Map configuration (reference .pom format), written by pomnet\n\n";
  if (pom.has_room()) {
    out += "ROOM " + std::to_string(pom.view_width) + " " + std::to_string(pom.view_height) + " " +
           std::to_string(pom.nb_cameras) + " " + std::to_string(pom.nb_locations) + "\n\n";
    for (std::size_t c = 0; c < pom.rectangles.size(); ++c) {
      for (std::size_t k = 0; k < pom.rectangles[c].size(); ++k) {
        const PomRect& r = pom.rectangles[c][k];
        out += "RECTANGLE " + std::to_string(c) + " " + std::to_string(k) + " ";
        if (r.visible()) {
          out += std::to_string(r.xmin) + " " + std::to_string(r.ymin) + " " + std::to_string(r.xmax) +
                 " " + std::to_string(r.ymax) + "\n";
        } else {
          out += "notvisible\n";
        }
      }
    }
    out += "\n";
  }
  auto num = [&](const char* key, const std::optional<double>& v) {
    if (v) out += std::string(key) + " " + number_text(*v) + "\n";
  };
  auto integer = [&](const char* key, const std::optional<int>& v) {
    if (v) out += std::string(key) + " " + std::to_string(*v) + "\n";
  };
  auto fmt = [&](const char* key, const std::string& v) {
    if (!v.empty()) out += std::string(key) + " " + format_text(v) + "\n";
  };
  num("PRIOR", pom.prior);
  num("SIGMA_IMAGE_DENSITY", pom.sigma_image_density);
  num("SMOOTHING_COEFFICIENT", pom.smoothing_coefficient);
  integer("MAX_NB_SOLVER_ITERATIONS", pom.max_nb_solver_iterations);
  num("ERROR_MAX", pom.error_max);
  integer("NB_STABLE_ERROR_FOR_CONVERGENCE", pom.nb_stable_error_for_convergence);
  num("PROBA_IGNORED", pom.proba_ignored);
  fmt("INPUT_VIEW_FORMAT", pom.input_view_format);
  fmt("RESULT_VIEW_FORMAT", pom.result_view_format);
  fmt("RESULT_FORMAT", pom.result_format);
  fmt("CONVERGENCE_VIEW_FORMAT", pom.convergence_view_format);
  for (const PomProcess& p : pom.processes) {
    out += "PROCESS " + std::to_string(p.first_frame) + " " + std::to_string(p.nb_frames) + "\n";
  }
  return out;
}

Status write_pom_file(const PomFile& pom, const std::string& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return Status::error(path + ": cannot open for writing");
  out << write_pom(pom);
  out.flush();
  if (!out) return Status::error(path + ": write error");
  return Status::ok_status();
}

}  // namespace pomnet
