#include "pomnet/metrics/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace pomnet::metrics {
namespace {

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string radius_name(double r) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", r);
  return buf;
}

// One row of the table and the CSV: name, and per system its text (table) and
// value (CSV; empty when not applicable).
struct Row {
  std::string table_name;  // empty: a section title with no values
  std::string csv_name;
  std::vector<std::string> table;
  std::vector<std::string> csv;
};

std::vector<Row> rows_of(const std::vector<Evaluation>& systems) {
  std::vector<Row> rows;
  auto add = [&](std::string tname, std::string cname, auto value_of, int digits) {
    Row r{std::move(tname), std::move(cname), {}, {}};
    for (const auto& e : systems) {
      const double v = value_of(e);
      if (std::isnan(v)) {
        r.table.push_back("/");
        r.csv.push_back("");
      } else {
        r.table.push_back(fixed(v, digits));
        r.csv.push_back(fixed(v, digits < 2 ? digits : 4));
      }
    }
    rows.push_back(std::move(r));
  };
  auto section = [&](std::string title) { rows.push_back(Row{std::move(title), "", {}, {}}); };
  auto count = [](long v) { return static_cast<double>(v); };
  add("mean [m]", "mean_m", [](const Evaluation& e) { return e.all.mean; }, 2);
  add("std [m]", "std_m", [](const Evaluation& e) { return e.all.std; }, 2);
  section("error boundaries");
  add("  95% [m]", "bound95_m", [](const Evaluation& e) { return e.all.bound95; }, 2);
  add("  99% [m]", "bound99_m", [](const Evaluation& e) { return e.all.bound99; }, 2);
  section("error boundaries (inliers only)");
  add("  95% [m]", "inlier_bound95_m", [](const Evaluation& e) { return e.inliers.bound95; }, 2);
  add("  99% [m]", "inlier_bound99_m", [](const Evaluation& e) { return e.inliers.bound99; }, 2);
  section("");
  add("phantom", "phantom",
      [&](const Evaluation& e) { return e.kind == EstimateKind::Uwb ? std::nan("") : count(e.phantoms); }, 0);
  add("missing", "missing", [&](const Evaluation& e) { return count(e.missing); }, 0);
  add("inaccurate", "inaccurate", [&](const Evaluation& e) { return count(e.inaccurate); }, 0);
  section("");
  add("frames", "frames", [&](const Evaluation& e) { return count(e.frames); }, 0);
  add("ground-truth points", "truth_points", [&](const Evaluation& e) { return count(e.truth_points); }, 0);
  add("detections", "detections", [&](const Evaluation& e) { return count(e.detections); }, 0);
  add("errors (all)", "errors", [&](const Evaluation& e) { return static_cast<double>(e.all.count); }, 0);
  add("errors (inliers)", "inlier_errors",
      [&](const Evaluation& e) { return static_cast<double>(e.inliers.count); }, 0);
  add("inlier mean [m]", "inlier_mean_m", [](const Evaluation& e) { return e.inliers.mean; }, 2);
  add("inlier std [m]", "inlier_std_m", [](const Evaluation& e) { return e.inliers.std; }, 2);
  // CLEAR metrics for every radius any system has (all share the options).
  std::vector<double> radii;
  for (const auto& e : systems) {
    for (const auto& c : e.clear) {
      if (std::find(radii.begin(), radii.end(), c.radius_m) == radii.end()) radii.push_back(c.radius_m);
    }
  }
  for (double r : radii) {
    const std::string rn = radius_name(r);
    section("CLEAR, Hungarian matching within " + rn + " m");
    auto clear_of = [r](const Evaluation& e) -> const ClearScore* {
      for (const auto& c : e.clear) {
        if (c.radius_m == r) return &c;
      }
      return nullptr;
    };
    auto field = [&](std::string tname, std::string cname, double ClearScore::*member, int digits) {
      add(std::move(tname), std::move(cname) + "@" + rn, [&](const Evaluation& e) {
        const ClearScore* c = clear_of(e);
        return c ? c->*member : std::nan("");
      }, digits);
    };
    field("  MODA [%]", "moda", &ClearScore::moda, 4);
    field("  MODP [%]", "modp", &ClearScore::modp, 4);
    field("  precision [%]", "precision", &ClearScore::precision, 4);
    field("  recall [%]", "recall", &ClearScore::recall, 4);
    // Percent in the table, fractions in the CSV.
    for (std::size_t k = rows.size() - 4; k < rows.size(); ++k) {
      for (auto& t : rows[k].table) {
        if (t != "/") t = fixed(std::stod(t) * 100.0, 1);
      }
    }
  }
  return rows;
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string csv_field(const std::string& s) {
  std::string out;
  for (char c : s) out += (c == ',' || c == '\n') ? ' ' : c;
  return out;
}

}  // namespace

namespace {

std::string table_text(const std::vector<std::string>& labels, const std::vector<Row>& rows) {
  std::size_t name_w = 0;
  for (const auto& r : rows) name_w = std::max(name_w, r.table_name.size());
  std::vector<std::size_t> col_w;
  for (const auto& l : labels) col_w.push_back(std::max<std::size_t>(l.size(), 8));
  std::ostringstream out;
  out << std::string(name_w, ' ');
  for (std::size_t i = 0; i < labels.size(); ++i) {
    out << "  " << std::string(col_w[i] - labels[i].size(), ' ') << labels[i];
  }
  out << '\n';
  for (const auto& r : rows) {
    if (r.table.empty()) {
      out << r.table_name << '\n';
      continue;
    }
    out << r.table_name << std::string(name_w - r.table_name.size(), ' ');
    for (std::size_t i = 0; i < r.table.size(); ++i) {
      out << "  " << std::string(col_w[i] > r.table[i].size() ? col_w[i] - r.table[i].size() : 0, ' ')
          << r.table[i];
    }
    out << '\n';
  }
  return out.str();
}

std::string csv_text(const std::vector<std::string>& labels, const std::vector<Row>& rows) {
  std::ostringstream out;
  out << "metric";
  for (const auto& l : labels) out << ',' << csv_field(l);
  out << '\n';
  for (const auto& r : rows) {
    if (r.csv.empty()) continue;
    out << r.csv_name;
    for (const auto& v : r.csv) out << ',' << v;
    out << '\n';
  }
  return out.str();
}

template <typename E>
std::vector<std::string> labels_of(const std::vector<E>& systems) {
  std::vector<std::string> out;
  for (const auto& e : systems) out.push_back(e.label);
  return out;
}

// The tracking table: counts, then per radius CLEAR MOT, the ID measures
// and the tag-id accuracy.
std::vector<Row> track_rows_of(const std::vector<TrackEvaluation>& systems) {
  std::vector<Row> rows;
  auto add = [&](std::string tname, std::string cname, auto value_of, int digits, bool percent) {
    Row r{std::move(tname), std::move(cname), {}, {}};
    for (const auto& e : systems) {
      const double v = value_of(e);
      if (std::isnan(v)) {
        r.table.push_back("/");
        r.csv.push_back("");
      } else {
        r.table.push_back(fixed(percent ? v * 100.0 : v, percent ? 1 : digits));
        r.csv.push_back(fixed(v, digits));
      }
    }
    rows.push_back(std::move(r));
  };
  auto section = [&](std::string title) { rows.push_back(Row{std::move(title), "", {}, {}}); };
  auto count = [](long v) { return static_cast<double>(v); };
  add("frames", "frames", [&](const TrackEvaluation& e) { return count(e.frames); }, 0, false);
  add("ground-truth points", "truth_points", [&](const TrackEvaluation& e) { return count(e.truth_points); }, 0, false);
  add("track points", "track_points", [&](const TrackEvaluation& e) { return count(e.track_points); }, 0, false);
  add("people", "people", [&](const TrackEvaluation& e) { return count(e.people); }, 0, false);
  add("tracks", "tracks", [&](const TrackEvaluation& e) { return count(e.tracks); }, 0, false);
  std::vector<double> radii;
  for (const auto& e : systems) {
    for (const auto& c : e.scores) {
      if (std::find(radii.begin(), radii.end(), c.radius_m) == radii.end()) radii.push_back(c.radius_m);
    }
  }
  for (double r : radii) {
    const std::string rn = radius_name(r);
    auto score_of = [r](const TrackEvaluation& e) -> const MotScore* {
      for (const auto& c : e.scores) {
        if (c.radius_m == r) return &c;
      }
      return nullptr;
    };
    auto field = [&](std::string tname, std::string cname, auto member, int digits, bool percent) {
      add(std::move(tname), std::move(cname) + "@" + rn, [&, member](const TrackEvaluation& e) {
        const MotScore* c = score_of(e);
        return c ? static_cast<double>(c->*member) : std::nan("");
      }, digits, percent);
    };
    section("CLEAR MOT, matching within " + rn + " m");
    field("  MOTA [%]", "mota", &MotScore::mota, 4, true);
    field("  MOTP [m]", "motp_m", &MotScore::motp_m, 3, false);
    field("  false positives", "fp", &MotScore::fp, 0, false);
    field("  misses", "fn", &MotScore::fn, 0, false);
    field("  ID switches", "id_switches", &MotScore::id_switches, 0, false);
    field("  fragmentations", "fragmentations", &MotScore::fragmentations, 0, false);
    field("  mostly tracked", "mostly_tracked", &MotScore::mostly_tracked, 0, false);
    field("  partially tracked", "partially_tracked", &MotScore::partially_tracked, 0, false);
    field("  mostly lost", "mostly_lost", &MotScore::mostly_lost, 0, false);
    section("ID measures within " + rn + " m");
    field("  IDF1 [%]", "idf1", &MotScore::idf1, 4, true);
    field("  IDP [%]", "idp", &MotScore::idp, 4, true);
    field("  IDR [%]", "idr", &MotScore::idr, 4, true);
    section("tag id within " + rn + " m");
    add("  tag accuracy [%]", "tag_accuracy@" + rn, [&](const TrackEvaluation& e) {
      const MotScore* c = score_of(e);
      return c && c->tag_bound > 0 ? c->tag_accuracy : std::nan("");
    }, 4, true);
    field("  tag coverage [%]", "tag_coverage", &MotScore::tag_coverage, 4, true);
  }
  return rows;
}

}  // namespace

std::string format_table(const std::vector<Evaluation>& systems) {
  return table_text(labels_of(systems), rows_of(systems));
}

std::string format_csv(const std::vector<Evaluation>& systems) {
  return csv_text(labels_of(systems), rows_of(systems));
}

std::string format_tracks_table(const std::vector<TrackEvaluation>& systems) {
  return table_text(labels_of(systems), track_rows_of(systems));
}

std::string format_tracks_csv(const std::vector<TrackEvaluation>& systems) {
  return csv_text(labels_of(systems), track_rows_of(systems));
}

std::string cdf_svg(const std::vector<Evaluation>& systems, double inlier_threshold_m) {
  static const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"};
  const double panel_w = 400, panel_h = 300, left = 70, top = 40, gap = 110, bottom = 90;
  const double width = left + 2 * panel_w + gap + 30;
  const double height = top + panel_h + bottom;
  // Panel a spans to the largest 99.5 % bound (at least the inlier threshold),
  // rounded up to half a metre; panel b to the inlier threshold.
  double xmax_a = inlier_threshold_m;
  for (const auto& e : systems) xmax_a = std::max(xmax_a, error_bound(e.errors, 0.995));
  xmax_a = std::ceil(xmax_a * 2.0 - 1e-9) / 2.0;
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
    << "\" viewBox=\"0 0 " << width << ' ' << height << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  s << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  auto panel = [&](double x0, double xmax, bool inliers, const std::string& title) {
    auto px = [&](double v) { return x0 + v / xmax * panel_w; };
    auto py = [&](double v) { return top + (1.0 - v) * panel_h; };
    s << "<g>\n";
    // Grid and ticks.
    const double xstep = xmax <= 1.0 ? 0.1 : (xmax <= 2.5 ? 0.25 : 0.5);
    for (int i = 0; i * xstep <= xmax + 1e-9; ++i) {
      const double v = i * xstep;
      s << "<line x1=\"" << px(v) << "\" y1=\"" << top << "\" x2=\"" << px(v) << "\" y2=\""
        << top + panel_h << "\" stroke=\"#e5e5e5\"/>\n";
      s << "<line x1=\"" << px(v) << "\" y1=\"" << top + panel_h << "\" x2=\"" << px(v)
        << "\" y2=\"" << top + panel_h + 5 << "\" stroke=\"black\"/>\n";
      s << "<text x=\"" << px(v) << "\" y=\"" << top + panel_h + 19
        << "\" text-anchor=\"middle\">" << fixed(v, xstep < 0.25 ? 1 : 2) << "</text>\n";
    }
    for (int i = 0; i <= 10; ++i) {
      const double v = i / 10.0;
      s << "<line x1=\"" << x0 << "\" y1=\"" << py(v) << "\" x2=\"" << x0 + panel_w << "\" y2=\""
        << py(v) << "\" stroke=\"#e5e5e5\"/>\n";
      s << "<line x1=\"" << x0 - 5 << "\" y1=\"" << py(v) << "\" x2=\"" << x0 << "\" y2=\""
        << py(v) << "\" stroke=\"black\"/>\n";
      s << "<text x=\"" << x0 - 8 << "\" y=\"" << py(v) + 4 << "\" text-anchor=\"end\">"
        << fixed(v, 1) << "</text>\n";
    }
    for (double b : {0.95, 0.99}) {
      s << "<line x1=\"" << x0 << "\" y1=\"" << py(b) << "\" x2=\"" << x0 + panel_w << "\" y2=\""
        << py(b) << "\" stroke=\"#888\" stroke-dasharray=\"4 3\"/>\n";
      s << "<text x=\"" << x0 + panel_w - 4 << "\" y=\"" << py(b) + (b < 0.97 ? 14 : -4)
        << "\" text-anchor=\"end\" fill=\"#666\" font-size=\"10\">" << (b < 0.97 ? "95%" : "99%")
        << "</text>\n";
    }
    // Curves: the empirical CDF F(e) = share of errors <= e, drawn as steps.
    for (std::size_t k = 0; k < systems.size(); ++k) {
      std::vector<double> errs;
      for (double e : systems[k].errors) {
        if (!inliers || e <= inlier_threshold_m) errs.push_back(e);
      }
      if (errs.empty()) continue;
      const double n = static_cast<double>(errs.size());
      s << "<polyline fill=\"none\" stroke-width=\"1.8\" stroke=\"" << kColors[k % 6] << "\" points=\"";
      s << px(0) << ',' << py(0);
      const int steps = 800;
      double prev_f = 0;
      for (int i = 0; i <= steps; ++i) {
        const double x = xmax * i / steps;
        const auto cnt = std::upper_bound(errs.begin(), errs.end(), x) - errs.begin();
        const double f = static_cast<double>(cnt) / n;
        s << ' ' << fixed(px(x), 2) << ',' << fixed(py(prev_f), 2);
        if (f != prev_f) s << ' ' << fixed(px(x), 2) << ',' << fixed(py(f), 2);
        prev_f = f;
      }
      s << "\"/>\n";
    }
    // Axes and labels.
    s << "<rect x=\"" << x0 << "\" y=\"" << top << "\" width=\"" << panel_w << "\" height=\""
      << panel_h << "\" fill=\"none\" stroke=\"black\"/>\n";
    s << "<text x=\"" << x0 + panel_w / 2 << "\" y=\"" << top + panel_h + 40
      << "\" text-anchor=\"middle\">error [m]</text>\n";
    s << "<text transform=\"translate(" << x0 - 45 << ',' << top + panel_h / 2
      << ") rotate(-90)\" text-anchor=\"middle\">cumulative share of errors</text>\n";
    s << "<text x=\"" << x0 + panel_w / 2 << "\" y=\"" << top + panel_h + 62
      << "\" text-anchor=\"middle\" font-size=\"13\">" << xml_escape(title) << "</text>\n";
    // Legend, bottom right inside the plot.
    const double lx = x0 + panel_w - 150;
    double ly = top + panel_h - 14 - 18.0 * static_cast<double>(systems.size() - 1);
    if (ly < top + 60) ly = top + 60;
    s << "<rect x=\"" << lx - 8 << "\" y=\"" << ly - 14 << "\" width=\"150\" height=\""
      << 18.0 * static_cast<double>(systems.size()) + 6 << "\" fill=\"white\" stroke=\"#999\"/>\n";
    for (std::size_t k = 0; k < systems.size(); ++k) {
      const double y = ly + 18.0 * static_cast<double>(k);
      s << "<line x1=\"" << lx << "\" y1=\"" << y - 4 << "\" x2=\"" << lx + 24 << "\" y2=\""
        << y - 4 << "\" stroke-width=\"2\" stroke=\"" << kColors[k % 6] << "\"/>\n";
      s << "<text x=\"" << lx + 30 << "\" y=\"" << y << "\">" << xml_escape(systems[k].label)
        << "</text>\n";
    }
    s << "</g>\n";
  };
  panel(left, xmax_a, false, "(a) The complete error CDF");
  panel(left + panel_w + gap, inlier_threshold_m, true,
        "(b) The error CDF for the inliers only (threshold: " + fixed(inlier_threshold_m, 1) + " m)");
  s << "</svg>\n";
  return s.str();
}

}  // namespace pomnet::metrics
