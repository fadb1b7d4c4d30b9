#include "pomnet/metrics/csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <istream>
#include <map>
#include <ostream>
#include <string_view>

namespace pomnet::metrics {
namespace {

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      out.push_back(line.substr(start));
      return out;
    }
    out.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// Reads records after checking the header; calls on_row(fields, line_no).
class Reader {
 public:
  Reader(std::istream& in, std::string name, std::string_view header, std::size_t fields)
      : in_(in), name_(std::move(name)), header_(header), fields_(fields) {}

  template <typename OnRow>
  Status run(OnRow on_row) {
    std::string line;
    bool header_seen = false;
    while (std::getline(in_, line)) {
      ++line_no_;
      const std::string_view l = trim(line);
      if (l.empty() || l.front() == '#') continue;
      std::vector<std::string_view> f = split(l);
      for (auto& x : f) x = trim(x);
      if (!header_seen) {
        std::string joined;
        for (std::size_t i = 0; i < f.size(); ++i) {
          if (i > 0) joined += ',';
          joined += f[i];
        }
        if (joined != header_) {
          return error("expected the header line '" + std::string(header_) + "', found '" +
                       std::string(l) + "'");
        }
        header_seen = true;
        continue;
      }
      if (f.size() != fields_) {
        return error("expected " + std::to_string(fields_) + " fields, found " +
                     std::to_string(f.size()));
      }
      if (Status st = on_row(f); !st.ok()) return st;
    }
    if (in_.bad()) return Status::error(name_ + ": read error");
    if (!header_seen) {
      return Status::error(name_ + ": empty file, expected the header line '" +
                           std::string(header_) + "'");
    }
    return Status::ok_status();
  }

  Status error(const std::string& what) const {
    return Status::error(name_ + ":" + std::to_string(line_no_) + ": " + what);
  }

  Status number(std::string_view field, const char* what, double& out) const {
    if (field.empty()) return error(std::string("field '") + what + "' is empty");
    const char* end = field.data() + field.size();
    auto [ptr, ec] = std::from_chars(field.data(), end, out);
    if (ec != std::errc() || ptr != end || !std::isfinite(out)) {
      return error(std::string("field '") + what + "' is not a finite number: '" +
                   std::string(field) + "'");
    }
    return Status::ok_status();
  }

  Status integer(std::string_view field, const char* what, std::int64_t& out) const {
    if (field.empty()) return error(std::string("field '") + what + "' is empty");
    const char* end = field.data() + field.size();
    auto [ptr, ec] = std::from_chars(field.data(), end, out);
    if (ec != std::errc() || ptr != end) {
      return error(std::string("field '") + what + "' is not an integer: '" +
                   std::string(field) + "'");
    }
    return Status::ok_status();
  }

  std::size_t line_no() const { return line_no_; }

 private:
  std::istream& in_;
  std::string name_;
  std::string_view header_;
  std::size_t fields_;
  std::size_t line_no_ = 0;
};

template <typename T, typename Parse>
Result<T> read_file(const std::string& path, Parse parse) {
  std::ifstream in(path);
  if (!in) return Status::error(path + ": cannot open for reading");
  return parse(in, path);
}

}  // namespace

Result<GroundTruth> parse_truth(std::istream& in, const std::string& name) {
  Reader r(in, name, kTruthHeader, 6);
  GroundTruth gt;
  std::map<std::int64_t, std::size_t> index;  // frame -> position in gt.frames
  std::map<std::int64_t, std::size_t> first_line;
  Status st = r.run([&](const std::vector<std::string_view>& f) -> Status {
    std::int64_t frame = 0;
    std::int64_t time = 0;
    if (auto s = r.integer(f[0], "frame", frame); !s.ok()) return s;
    if (frame < 0) return r.error("field 'frame' is negative");
    if (auto s = r.integer(f[1], "time_ns", time); !s.ok()) return s;
    auto [it, inserted] = index.try_emplace(frame, gt.frames.size());
    if (inserted) {
      gt.frames.push_back(TruthFrame{frame, time, {}});
      first_line[frame] = r.line_no();
    } else if (gt.frames[it->second].time_ns != time) {
      return r.error("frame " + std::to_string(frame) + " has time_ns " + std::to_string(time) +
                     " here but " + std::to_string(gt.frames[it->second].time_ns) + " on line " +
                     std::to_string(first_line[frame]));
    }
    if (f[2].empty() && f[3].empty() && f[4].empty() && f[5].empty()) return Status::ok_status();
    if (f[2].empty()) return r.error("field 'person' is empty");
    TruthPoint p;
    p.person = std::string(f[2]);
    p.tag = std::string(f[3]);
    if (auto s = r.number(f[4], "x", p.pos.x); !s.ok()) return s;
    if (auto s = r.number(f[5], "y", p.pos.y); !s.ok()) return s;
    for (const auto& q : gt.frames[it->second].points) {
      if (q.person == p.person) {
        return r.error("person '" + p.person + "' appears twice in frame " + std::to_string(frame));
      }
    }
    gt.frames[it->second].points.push_back(std::move(p));
    return Status::ok_status();
  });
  if (!st.ok()) return st;
  std::vector<TruthFrame> sorted;
  sorted.reserve(gt.frames.size());
  for (auto& [frame, i] : index) sorted.push_back(std::move(gt.frames[i]));
  gt.frames = std::move(sorted);
  return gt;
}

Result<std::vector<Detection>> parse_detections(std::istream& in, const std::string& name) {
  Reader r(in, name, kDetectionsHeader, 6);
  std::vector<Detection> out;
  Status st = r.run([&](const std::vector<std::string_view>& f) -> Status {
    Detection d;
    if (!f[0].empty()) {
      if (auto s = r.integer(f[0], "frame", d.frame); !s.ok()) return s;
      if (d.frame < 0) return r.error("field 'frame' is negative");
    }
    std::int64_t t = 0;
    if (f[1].empty() && f[0].empty()) return r.error("both 'frame' and 'time_ns' are empty");
    if (!f[1].empty()) {
      if (auto s = r.integer(f[1], "time_ns", t); !s.ok()) return s;
    }
    d.time_ns = t;
    if (auto s = r.number(f[2], "x", d.pos.x); !s.ok()) return s;
    if (auto s = r.number(f[3], "y", d.pos.y); !s.ok()) return s;
    if (!f[4].empty()) {
      if (auto s = r.number(f[4], "p", d.p); !s.ok()) return s;
      if (d.p < 0 || d.p > 1) return r.error("field 'p' is outside [0, 1]");
    }
    d.tag = std::string(f[5]);
    out.push_back(std::move(d));
    return Status::ok_status();
  });
  if (!st.ok()) return st;
  return out;
}

Result<std::vector<UwbSample>> parse_uwb_log(std::istream& in, const std::string& name) {
  Reader r(in, name, kUwbHeader, 6);
  std::vector<UwbSample> out;
  Status st = r.run([&](const std::vector<std::string_view>& f) -> Status {
    UwbSample s;
    if (f[0].empty()) return r.error("field 'tag' is empty");
    s.tag = std::string(f[0]);
    std::int64_t t = 0;
    if (auto e = r.integer(f[1], "time_ns", t); !e.ok()) return e;
    s.time_ns = t;
    if (auto e = r.number(f[2], "x", s.x); !e.ok()) return e;
    if (auto e = r.number(f[3], "y", s.y); !e.ok()) return e;
    if (auto e = r.number(f[4], "z", s.z); !e.ok()) return e;
    if (auto e = r.number(f[5], "sigma", s.sigma); !e.ok()) return e;
    if (s.sigma < 0) return r.error("field 'sigma' is negative");
    out.push_back(std::move(s));
    return Status::ok_status();
  });
  if (!st.ok()) return st;
  return out;
}

const char* to_string(TrackPointState s) {
  switch (s) {
    case TrackPointState::Tentative: return "tentative";
    case TrackPointState::Confirmed: return "confirmed";
    case TrackPointState::Lost: return "lost";
  }
  return "?";
}

Result<std::vector<TrackPoint>> parse_tracks(std::istream& in, const std::string& name) {
  Reader r(in, name, kTracksHeader, 7);
  std::vector<TrackPoint> out;
  std::map<std::pair<std::int64_t, std::string>, std::size_t> seen;  // (frame, track) -> line
  Status st = r.run([&](const std::vector<std::string_view>& f) -> Status {
    TrackPoint t;
    if (auto s = r.integer(f[0], "frame", t.frame); !s.ok()) return s;
    if (t.frame < 0) return r.error("field 'frame' is negative");
    std::int64_t time = 0;
    if (auto s = r.integer(f[1], "time_ns", time); !s.ok()) return s;
    t.time_ns = time;
    if (f[2].empty()) return r.error("field 'track' is empty");
    t.track = std::string(f[2]);
    if (auto s = r.number(f[3], "x", t.pos.x); !s.ok()) return s;
    if (auto s = r.number(f[4], "y", t.pos.y); !s.ok()) return s;
    t.tag = std::string(f[5]);
    if (f[6].empty() || f[6] == "confirmed") {
      t.state = TrackPointState::Confirmed;
    } else if (f[6] == "tentative") {
      t.state = TrackPointState::Tentative;
    } else if (f[6] == "lost") {
      t.state = TrackPointState::Lost;
    } else {
      return r.error("field 'state' must be tentative, confirmed or lost, not '" + std::string(f[6]) +
                     "'");
    }
    auto [it, inserted] = seen.try_emplace({t.frame, t.track}, r.line_no());
    if (!inserted) {
      return r.error("track '" + t.track + "' appears twice in frame " + std::to_string(t.frame) +
                     " (also on line " + std::to_string(it->second) + ")");
    }
    out.push_back(std::move(t));
    return Status::ok_status();
  });
  if (!st.ok()) return st;
  return out;
}

Result<GroundTruth> read_truth_file(const std::string& path) {
  return read_file<GroundTruth>(path, [](std::istream& in, const std::string& n) { return parse_truth(in, n); });
}
Result<std::vector<Detection>> read_detections_file(const std::string& path) {
  return read_file<std::vector<Detection>>(
      path, [](std::istream& in, const std::string& n) { return parse_detections(in, n); });
}
Result<std::vector<UwbSample>> read_uwb_file(const std::string& path) {
  return read_file<std::vector<UwbSample>>(
      path, [](std::istream& in, const std::string& n) { return parse_uwb_log(in, n); });
}
Result<std::vector<TrackPoint>> read_tracks_file(const std::string& path) {
  return read_file<std::vector<TrackPoint>>(
      path, [](std::istream& in, const std::string& n) { return parse_tracks(in, n); });
}

namespace {
void put(std::ostream& out, double v) {
  char buf[32];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 4);
  (void)ec;
  out.write(buf, ptr - buf);
}
}  // namespace

void write_truth_row(std::ostream& out, std::int64_t frame, TimeNs time_ns,
                     const TruthPoint& point) {
  out << frame << ',' << time_ns << ',' << point.person << ',' << point.tag << ',';
  put(out, point.pos.x);
  out << ',';
  put(out, point.pos.y);
  out << '\n';
}

void write_detection_row(std::ostream& out, const Detection& d) {
  if (d.frame >= 0) out << d.frame;
  out << ',' << d.time_ns << ',';
  put(out, d.pos.x);
  out << ',';
  put(out, d.pos.y);
  out << ',';
  put(out, d.p);
  out << ',' << d.tag << '\n';
}

void write_uwb_row(std::ostream& out, const UwbSample& s) {
  out << s.tag << ',' << s.time_ns << ',';
  put(out, s.x);
  out << ',';
  put(out, s.y);
  out << ',';
  put(out, s.z);
  out << ',';
  put(out, s.sigma);
  out << '\n';
}

void write_track_row(std::ostream& out, const TrackPoint& t) {
  out << t.frame << ',' << t.time_ns << ',' << t.track << ',';
  put(out, t.pos.x);
  out << ',';
  put(out, t.pos.y);
  out << ',' << t.tag << ',' << to_string(t.state) << '\n';
}

}  // namespace pomnet::metrics
