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
#include "pomnet/options/options.hpp"
#include "pomnet/tools/commands.hpp"

namespace pomnet::tools {
namespace {

constexpr const char* kUsage = R"(--truth FILE --estimates FILE [--kind pom|uwb|tracks] [--label NAME]
                   [--estimates FILE [--kind ...] [--label ...]]... [options])";

constexpr const char* kDescription = R"(Scores one or more systems against ground truth with the seed paper's metrics
(section IV-E: error mean, std, 95 % and 99 % error bounds, the same over the
inliers, phantom / missing / inaccurate detections) and the CLEAR detection
metrics (MODA, MODP, precision, recall with Hungarian matching within a
radius). Prints a table with one column per system, laid out like the seed's
Tables II and III. Track files (--kind tracks) get a second table: CLEAR MOT
(MOTA, MOTP, false positives, misses, ID switches, fragmentations, mostly
tracked / lost; previous correspondences kept while within the radius), the ID
measures IDF1, IDP, IDR (whole trajectories matched one-to-one), and tag-id
accuracy (matched track-frames whose track wears the person's tag, among those
wearing one) with its coverage, per radius.)";

constexpr const char* kFiles = R"(Files (CSV, one header line exactly as below, then one record a line; blank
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
are counted as ignored.)";

enum class Kind { Pom, Uwb, Tracks };

struct System {
  std::string path;
  Kind kind = Kind::Pom;
  std::string label;
};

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
  metrics::EvalOptions eval_options;
  metrics::TrackEvalOptions track_options;
  bool radii_given = false;
  Kind default_kind = Kind::Pom;
  CLI::App app{kDescription, "pomnet eval"};
  options::setup(app, kUsage, kFiles);
  const std::string sys = "Systems (--kind and --label after an --estimates, before the next, apply to it)";
  options::add_parsed(app, "--estimates", "FILE", "a system's output; starts a new column",
                      [&](const std::string& v) {
                        systems.push_back(System{v, default_kind, ""});
                        return Status::ok_status();
                      })
      ->trigger_on_parse()
      ->group(sys);
  options::add_parsed(
      app, "--kind", "pom|uwb|tracks",
      "pom (default): FILE is a detections CSV, matched to the\n"
      "truth by nearest point (no identity). uwb: FILE is a UWB\n"
      "log, each truth point takes the reading of its own tag\n"
      "nearest in time within --uwb-window. tracks: FILE is a\n"
      "tracks CSV, matched by frame number.",
      [&](const std::string& v) {
        Kind k;
        if (v == "pom") k = Kind::Pom;
        else if (v == "uwb") k = Kind::Uwb;
        else if (v == "tracks") k = Kind::Tracks;
        else return Status::error("must be pom, uwb or tracks, not '" + v + "'");
        (systems.empty() ? default_kind : systems.back().kind) = k;
        return Status::ok_status();
      })
      ->trigger_on_parse()
      ->group(sys);
  options::add_parsed(app, "--label", "NAME", "the column name (default: the file name)",
                      [&](const std::string& v) {
                        if (systems.empty()) return Status::error("must follow the --estimates it names");
                        systems.back().label = v;
                        return Status::ok_status();
                      })
      ->trigger_on_parse()
      ->group(sys);
  app.add_option("--truth", truth_path, "ground truth CSV (required)")->option_text("FILE");
  app.add_option("--out-csv", out_csv, "write the pom/uwb table's numbers as CSV (metric,<label>...)")
      ->option_text("FILE");
  app.add_option("--cdf", cdf_path, "write the error CDF as SVG: (a) all errors, (b) inliers")->option_text("FILE");
  app.add_option("--inlier-threshold", eval_options.inlier_threshold_m, "inlier / phantom / missing distance, m")
      ->option_text("M")
      ->check(options::positive());
  options::add_parsed(app, "--radius", "M", "CLEAR matching radius, m; repeatable (default 0.5 and 1)",
                      [&](const std::string& v) {
                        std::string t = v;
                        if (auto e = options::positive()(t); !e.empty()) return Status::error(e);
                        if (!radii_given) eval_options.clear_radii_m.clear();
                        radii_given = true;
                        eval_options.clear_radii_m.push_back(std::stod(v));
                        return Status::ok_status();
                      })
      ->trigger_on_parse();
  app.add_option("--uwb-window", eval_options.uwb_window_s, "for --kind uwb: max |reading time - frame time|, s")
      ->option_text("S")
      ->check(options::non_negative());
  options::add_choice(app, "--match", eval_options.match,
                      {{"frame", metrics::MatchBy::Frame}, {"time", metrics::MatchBy::Time}},
                      "pom: detection to truth frame by frame number\n"
                      "or by nearest time_ns within --time-tolerance");
  app.add_option("--time-tolerance", eval_options.time_tolerance_s, "for --match time, s")
      ->option_text("S")
      ->check(options::non_negative());
  app.add_option("--min-p", eval_options.min_probability, "ignore detections with p below P (0: keep all)")
      ->option_text("P")
      ->check(options::non_negative());
  app.add_flag("--include-lost", track_options.include_lost,
               "tracks: score the rows of lost tracks too (default: confirmed only)");
  app.add_flag("--include-tentative", track_options.include_tentative,
               "tracks: score the rows of tentative tracks too");
  app.add_option("--tracks-csv", tracks_csv, "write the tracking table's numbers as CSV")->option_text("FILE");
  if (const auto code = options::parse(app, argc, argv)) return *code;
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
  track_options.radii_m = eval_options.clear_radii_m;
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
      r = metrics::evaluate_uwb(*truth, *log, eval_options);
    } else {
      auto dets = metrics::read_detections_file(s.path);
      if (!dets) {
        std::fprintf(stderr, "pomnet eval: %s\n", dets.error().c_str());
        return 1;
      }
      r = metrics::evaluate_detections(*truth, *dets, eval_options);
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
      !write_file(cdf_path, metrics::cdf_svg(results, eval_options.inlier_threshold_m))) {
    return 1;
  }
  if (!tracks_csv.empty() && !write_file(tracks_csv, metrics::format_tracks_csv(track_results))) return 1;
  return 0;
}

}  // namespace pomnet::tools
