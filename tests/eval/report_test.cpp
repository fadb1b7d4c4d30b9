#include <gtest/gtest.h>

#include "pomnet/metrics/report.hpp"

namespace pomnet::metrics {
namespace {

std::vector<Evaluation> two_systems() {
  GroundTruth gt;
  for (int f = 0; f < 50; ++f) {
    gt.frames.push_back(TruthFrame{f, f * 40, {{"a", "1", {0, 0}}, {"b", "2", {3, 3}}}});
  }
  std::vector<Detection> dets;
  std::vector<UwbSample> log;
  for (int f = 0; f < 50; ++f) {
    dets.push_back(Detection{f, f * 40, {0.01 * f, 0}, 1, ""});
    if (f % 10 != 0) dets.push_back(Detection{f, f * 40, {3, 3.2}, 1, ""});
    log.push_back(UwbSample{"1", f * 40, 0.2, 0, 1, 0.1});
    log.push_back(UwbSample{"2", f * 40, 3, 3 + (f % 7 == 0 ? 1.5 : 0.1), 1, 0.1});
  }
  auto pom = evaluate_detections(gt, dets, EvalOptions{});
  auto uwb = evaluate_uwb(gt, log, EvalOptions{});
  EXPECT_TRUE(pom.ok() && uwb.ok());
  pom->label = "Camera-based POM";
  uwb->label = "UWB <tags>";
  return {std::move(uwb).value(), std::move(pom).value()};
}

TEST(Report, TableHasAColumnPerSystemAndSeedRows) {
  const std::string t = format_table(two_systems());
  for (const char* s : {"UWB <tags>", "Camera-based POM", "mean [m]", "std [m]",
                        "error boundaries (inliers only)", "  95% [m]", "  99% [m]", "phantom",
                        "missing", "inaccurate", "MODA [%]", "within 0.5 m", "within 1 m"}) {
    EXPECT_NE(t.find(s), std::string::npos) << s << "\n" << t;
  }
  // Phantoms do not apply to UWB: "/" in its column.
  const auto line = t.substr(t.find("phantom"), t.find('\n', t.find("phantom")) - t.find("phantom"));
  EXPECT_NE(line.find('/'), std::string::npos) << line;
}

TEST(Report, CsvRowsAreNumbers) {
  const std::string c = format_csv(two_systems());
  EXPECT_EQ(c.substr(0, c.find('\n')), "metric,UWB <tags>,Camera-based POM");
  EXPECT_NE(c.find("\nmissing,0,5\n"), std::string::npos) << c;
  EXPECT_NE(c.find("\nphantom,,0\n"), std::string::npos) << c;
  EXPECT_NE(c.find("\nmoda@0.5,"), std::string::npos) << c;
}

TEST(Report, SvgHasTwoPanelsAndACurvePerSystem) {
  const std::string s = cdf_svg(two_systems(), 1.0);
  EXPECT_EQ(s.rfind("<svg", 0), 0u);
  EXPECT_NE(s.find("</svg>"), std::string::npos);
  std::size_t curves = 0;
  for (std::size_t p = s.find("<polyline"); p != std::string::npos; p = s.find("<polyline", p + 1)) ++curves;
  EXPECT_EQ(curves, 4u);  // 2 systems x 2 panels
  EXPECT_NE(s.find("UWB &lt;tags&gt;"), std::string::npos);
  EXPECT_NE(s.find("inliers only"), std::string::npos);
}

}  // namespace
}  // namespace pomnet::metrics
