// pomnet pom on the original POM program's own test data: the same cells above
// 0.5 and every probability within 1e-4 of the files the original wrote.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "pomnet/pom_file.hpp"

namespace pomnet {
namespace {

namespace fs = std::filesystem;

const fs::path kReference = fs::path(POMNET_SHARED_DIR) / "pom-reference";

std::vector<double> read_probabilities(const fs::path& path) {
  std::ifstream in(path);
  std::vector<double> out;
  int k = 0;
  double p = 0;
  while (in >> k >> p) {
    EXPECT_EQ(k, static_cast<int>(out.size())) << path;
    out.push_back(p);
  }
  return out;
}

struct Case {
  const char* solver;
  double proba_ignored;
  const char* expected_dir;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.solver << ", PROBA_IGNORED " << c.proba_ignored << ", " << c.expected_dir;
}

class ReferenceTest : public ::testing::TestWithParam<Case> {};

TEST_P(ReferenceTest, MatchesTheOriginalProgram) {
  if (!fs::exists(kReference / "test.pom")) {
    GTEST_SKIP() << "shared reference data absent: " << (kReference / "test.pom")
                 << " not found (POMNET_SHARED_DIR=" << POMNET_SHARED_DIR << ")";
  }
  const Case c = GetParam();
  const fs::path tmp = fs::temp_directory_path() /
                       ("pomnet-pom-ref-" + std::string(c.solver) + "-" + std::to_string(c.proba_ignored != 1.0) +
                        "-" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  // The shipped config, with its outputs redirected into tmp and PROBA_IGNORED
  // set for the case; views are read from the read-only reference folder.
  auto pom = read_pom_file((kReference / "test.pom").string());
  ASSERT_TRUE(pom.ok()) << pom.error();
  pom->proba_ignored = c.proba_ignored;
  pom->result_format = (tmp / "proba-f%f.dat").string();
  pom->result_view_format = (tmp / "result-f%f-c%c.png").string();
  pom->processes = {{160, 10}};
  const fs::path config = tmp / "test.pom";
  ASSERT_TRUE(write_pom_file(*pom, config.string()).ok());

  const std::string cmd = std::string("\"") + POMNET_EXE + "\" pom \"" + config.string() + "\" --base-dir \"" +
                          kReference.string() + "\" --solver " + c.solver + " --quiet";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;

  for (int f = 160; f < 170; ++f) {
    const auto got = read_probabilities(tmp / ("proba-f" + std::to_string(f) + ".dat"));
    const auto want = read_probabilities(kReference / c.expected_dir / ("proba-f" + std::to_string(f) + ".dat"));
    ASSERT_EQ(want.size(), 1332u);
    ASSERT_EQ(got.size(), want.size()) << "frame " << f;
    int above = 0;
    for (std::size_t k = 0; k < want.size(); ++k) {
      EXPECT_NEAR(got[k], want[k], 1e-4) << "frame " << f << " location " << k;
      EXPECT_EQ(got[k] > 0.5, want[k] > 0.5) << "frame " << f << " location " << k;
      above += want[k] > 0.5;
    }
    EXPECT_GT(above, 0) << "frame " << f;  // the test has people in it
    for (int cam = 0; cam < 2; ++cam) {
      EXPECT_TRUE(fs::exists(tmp / ("result-f" + std::to_string(f) + "-c" + std::to_string(cam) + ".png")));
    }
  }
  fs::remove_all(tmp);
}

INSTANTIATE_TEST_SUITE_P(BothSolvers, ReferenceTest,
                         ::testing::Values(Case{"naive", 0.99, "expected"}, Case{"fast", 0.99, "expected"},
                                           Case{"naive", 1.0, "expected-exact"},
                                           Case{"fast", 1.0, "expected-exact"}),
                         [](const auto& p) {
                           return std::string(p.param.solver) +
                                  (p.param.proba_ignored == 1.0 ? "_exact" : "_ignored099");
                         });

}  // namespace
}  // namespace pomnet
