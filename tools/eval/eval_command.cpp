// pomnet eval: score detections or UWB readings against ground truth with the
// seed paper's metrics and CLEAR MODA/MODP (see pomnet/metrics/metrics.hpp),
// and tracks with CLEAR MOT, IDF1 and tag-id accuracy (tracking.hpp).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "pomnet/metrics/csv.hpp"
#include "pomnet/metrics/metrics.hpp"
#include "pomnet/metrics/report.hpp"
#include "pomnet/metrics/tracking.hpp"
#include "pomnet/tools/commands.hpp"

namespace pomnet::tools {
namespace {

constexpr const char* kUsage = R"(usage: pomnet eval --truth FILE --estimates FILE [--kind pom|uwb|tracks] [--label NAME]
                   [--estimates FILE [--kind ...] [--label ...]]... [options]

Scores one or more systems against ground truth with the seed paper's metrics
(section IV-E: error mean, std, 95 % and 99 % error bounds, the same over the
inliers, phantom / missing / inaccurate detections) and the CLEAR detection
metrics (MODA, MODP, precision, recall with Hungarian matching within a
radius). Prints a table with one column per system, laid out like the seed's
Tables II and III. Track files (--kind tracks) get a second table: CLEAR MOT
(MOTA, MOTP, false positives, misses, ID switches, fragmentations, mostly
tracked / lost; previous correspondences kept while within the radius), the ID
measures IDF1, IDP, IDR (whole trajectories matched one-to-one), and tag-id
accuracy (matched track-frames whose track wears the person's tag, among those
wearing one) with its coverage, per radius.

Systems:
  --estimates FILE     a system's output; starts a new column. --kind and
                       --label after it (before the next --estimates) apply to it.
  --kind pom|uwb|tracks
                       pom (default): FILE is a detections CSV, matched to the
                       truth by nearest point (no identity). uwb: FILE is a UWB
                       log, each truth point takes the reading of its own tag
                       nearest in time within --uwb-window. tracks: FILE is a
                       tracks CSV, matched by frame number.
  --label NAME         the column name (default: the file name).

Options:
  --truth FILE             ground truth CSV (required)
  --out-csv FILE           write the pom/uwb table's numbers as CSV (metric,<label>...)
  --cdf FILE               write the error CDF as SVG: (a) all errors, (b) inliers
  --inlier-threshold M     inlier / phantom / missing distance, m (default 1.0)
  --radius M               CLEAR matching radius, m; repeatable (default 0.5 and 1)
  --uwb-window S           for --kind uwb: max |reading time - frame time|, s (default 0.5)
  --match frame|time       pom: detection to truth frame by frame number (default)
                           or by nearest time_ns within --time-tolerance
  --time-tolerance S       for --match time, s (default 0.02)
  --min-p P                ignore detections with p below P (default 0: keep all)
  --include-lost           tracks: score the rows of lost tracks too (default:
                           confirmed only)
  --include-tentative      tracks: score the rows of tentative tracks too
  --tracks-csv FILE        write the tracking table's numbers as CSV
  --help                   this text

Files (CSV, one header line exactly as below, then one record a line; blank
lines and lines starting with '#' are skipped; no quoting; times UTC ns,
coordinates room metres):
  ground truth   frame,time_ns,person,tag,x,y
                 one row per person per frame; a frame with nobody in it is one
                 row with person, tag, x, y empty; tag may be empty.
  detections     frame,time_ns,x,y,p,tag
                 one row per detected person; frame may be empty with
                 --match time; p empty means 1; tag empty when none.
  UWB log        tag,time_ns,x,y,z,sigma
                 one row per reading; sigma the reported standard error, m.
  tracks         frame,time_ns,track,x,y,tag,state
                 one row per track per frame; tag empty when the track wears
                 none; state tentative, confirmed or lost (empty: confirmed).
Only frames present in the truth file are scored; detections in other frames
are counted as ignored.
)";

enum class Kind { Pom, Uwb, Tracks };

struct System {
  std::string path;
  Kind kind = Kind::Pom;
  std::string label;
};

bool parse_double(const char* s, double& out) {
  char* end = nullptr;
  out = std::strtod(s, &end);
  return end != s && *end == '\0';
}

std::string stem(const std::string& path) {
  std::string name = path.substr(path.find_last_of('/') + 1);
  const auto dot = name.find_last_of('.');
  return dot == std::string::npos || dot == 0 ? name : name.substr(0, dot);
}

bool write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) {
    std::fprintf(stderr, "pomnet eval: cannot write %s\n", path.c_str());
    return false;
  }
  return true;
}

}  // namespace

int run_eval(int argc, char** argv) {
  std::string truth_path, out_csv, cdf_path, tracks_csv;
  std::vector<System> systems;
  metrics::EvalOptions options;
  metrics::TrackEvalOptions track_options;
  bool radii_given = false;
  Kind default_kind = Kind::Pom;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    auto value = [&](const char*& out) {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "pomnet eval: %s needs a value (see --help)\n", argv[i]);
        return false;
      }
      out = argv[++i];
      return true;
    };
    auto number = [&](double& out, double min_value) {
      const char* v = nullptr;
      if (!value(v)) return false;
      if (!parse_double(v, out) || !(out >= min_value)) {
        std::fprintf(stderr, "pomnet eval: %s: not a number >= %g: '%s'\n", argv[i - 1], min_value, v);
        return false;
      }
      return true;
    };
    const char* v = nullptr;
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--truth") {
      if (!value(v)) return 2;
      truth_path = v;
    } else if (a == "--estimates") {
      if (!value(v)) return 2;
      systems.push_back(System{v, default_kind, ""});
    } else if (a == "--kind") {
      if (!value(v)) return 2;
      Kind k;
      if (std::string_view(v) == "pom") {
        k = Kind::Pom;
      } else if (std::string_view(v) == "uwb") {
        k = Kind::Uwb;
      } else if (std::string_view(v) == "tracks") {
        k = Kind::Tracks;
      } else {
        std::fprintf(stderr, "pomnet eval: --kind must be pom, uwb or tracks, not '%s'\n", v);
        return 2;
      }
      (systems.empty() ? default_kind : systems.back().kind) = k;
    } else if (a == "--label") {
      if (!value(v)) return 2;
      if (systems.empty()) {
        std::fprintf(stderr, "pomnet eval: --label must follow the --estimates it names\n");
        return 2;
      }
      systems.back().label = v;
    } else if (a == "--out-csv") {
      if (!value(v)) return 2;
      out_csv = v;
    } else if (a == "--tracks-csv") {
      if (!value(v)) return 2;
      tracks_csv = v;
    } else if (a == "--include-lost") {
      track_options.include_lost = true;
    } else if (a == "--include-tentative") {
      track_options.include_tentative = true;
    } else if (a == "--cdf") {
      if (!value(v)) return 2;
      cdf_path = v;
    } else if (a == "--inlier-threshold") {
      if (!number(options.inlier_threshold_m, 1e-9)) return 2;
    } else if (a == "--radius") {
      double r = 0;
      if (!number(r, 1e-9)) return 2;
      if (!radii_given) options.clear_radii_m.clear();
      radii_given = true;
      options.clear_radii_m.push_back(r);
    } else if (a == "--uwb-window") {
      if (!number(options.uwb_window_s, 0)) return 2;
    } else if (a == "--time-tolerance") {
      if (!number(options.time_tolerance_s, 0)) return 2;
    } else if (a == "--min-p") {
      if (!number(options.min_probability, 0)) return 2;
    } else if (a == "--match") {
      if (!value(v)) return 2;
      if (std::string_view(v) == "frame") {
        options.match = metrics::MatchBy::Frame;
      } else if (std::string_view(v) == "time") {
        options.match = metrics::MatchBy::Time;
      } else {
        std::fprintf(stderr, "pomnet eval: --match must be frame or time, not '%s'\n", v);
        return 2;
      }
    } else {
      std::fprintf(stderr, "pomnet eval: unknown option '%s' (see --help)\n", argv[i]);
      return 2;
    }
  }
  if (truth_path.empty() || systems.empty()) {
    std::fprintf(stderr, "pomnet eval: --truth and at least one --estimates are required (see --help)\n");
    return 2;
  }
  auto is_tracks = [](const System& s) { return s.kind == Kind::Tracks; };
  const bool any_tracks = std::any_of(systems.begin(), systems.end(), is_tracks);
  const bool any_detections = !std::all_of(systems.begin(), systems.end(), is_tracks);
  if ((!out_csv.empty() || !cdf_path.empty()) && !any_detections) {
    std::fprintf(stderr,
                 "pomnet eval: --out-csv and --cdf are for pom and uwb systems; use --tracks-csv for tracks\n");
    return 2;
  }
  if (!tracks_csv.empty() && !any_tracks) {
    std::fprintf(stderr, "pomnet eval: --tracks-csv needs a --kind tracks system\n");
    return 2;
  }
  auto truth = metrics::read_truth_file(truth_path);
  if (!truth) {
    std::fprintf(stderr, "pomnet eval: %s\n", truth.error().c_str());
    return 1;
  }
  track_options.radii_m = options.clear_radii_m;
  std::vector<metrics::Evaluation> results;
  std::vector<metrics::TrackEvaluation> track_results;
  for (const auto& s : systems) {
    const std::string label = s.label.empty() ? stem(s.path) : s.label;
    if (s.kind == Kind::Tracks) {
      auto rows = metrics::read_tracks_file(s.path);
      if (!rows) {
        std::fprintf(stderr, "pomnet eval: %s\n", rows.error().c_str());
        return 1;
      }
      auto r = metrics::evaluate_tracks(*truth, *rows, track_options);
      if (!r) {
        std::fprintf(stderr, "pomnet eval: %s: %s\n", s.path.c_str(), r.error().c_str());
        return 1;
      }
      r->label = label;
      if (r->ignored_points > 0) {
        std::fprintf(stderr,
                     "pomnet eval: %s: %ld track rows ignored (not in a truth frame, or a state not scored)\n",
                     s.path.c_str(), r->ignored_points);
      }
      track_results.push_back(std::move(r).value());
      continue;
    }
    Result<metrics::Evaluation> r = Status::error("");
    if (s.kind == Kind::Uwb) {
      auto log = metrics::read_uwb_file(s.path);
      if (!log) {
        std::fprintf(stderr, "pomnet eval: %s\n", log.error().c_str());
        return 1;
      }
      r = metrics::evaluate_uwb(*truth, *log, options);
    } else {
      auto dets = metrics::read_detections_file(s.path);
      if (!dets) {
        std::fprintf(stderr, "pomnet eval: %s\n", dets.error().c_str());
        return 1;
      }
      r = metrics::evaluate_detections(*truth, *dets, options);
    }
    if (!r) {
      std::fprintf(stderr, "pomnet eval: %s: %s\n", s.path.c_str(), r.error().c_str());
      return 1;
    }
    r->label = label;
    if (r->ignored_detections > 0) {
      std::fprintf(stderr, "pomnet eval: %s: %ld detections ignored (not in a truth frame or below --min-p)\n",
                   s.path.c_str(), r->ignored_detections);
    }
    results.push_back(std::move(r).value());
  }
  if (!results.empty()) std::fputs(metrics::format_table(results).c_str(), stdout);
  if (!track_results.empty()) {
    if (!results.empty()) std::fputs("\n", stdout);
    std::fputs(metrics::format_tracks_table(track_results).c_str(), stdout);
  }
  if (!out_csv.empty() && !write_file(out_csv, metrics::format_csv(results))) return 1;
  if (!cdf_path.empty() &&
      !write_file(cdf_path, metrics::cdf_svg(results, options.inlier_threshold_m))) {
    return 1;
  }
  if (!tracks_csv.empty() && !write_file(tracks_csv, metrics::format_tracks_csv(track_results))) return 1;
  return 0;
}

}  // namespace pomnet::tools
