// `boogie cpg` as a user runs it.
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "boogie/analysis/oscillator_events.hpp"
#include "cli_runner.hpp"

namespace boogie::test {
namespace {

TEST(CpgCli, WritesACsvWithAHeaderAndAPlot) {
  const auto dir = fresh_dir("cpg");
  const auto csv = dir / "tripod.csv";
  const auto png = dir / "tripod.png";
  const auto r = run_boogie("cpg --gait tripod --duration 2 --csv " + csv.string() + " --plot " + png.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream f(csv);
  std::string header;
  std::getline(f, header);
  EXPECT_EQ(header.rfind("t_s,x_L1_hip,y_L1_hip,x_L1_knee", 0), 0U) << header;
  EXPECT_NE(header.find("q_ref_L6_ankle_rad"), std::string::npos);
  int columns = 1;
  for (char c : header) columns += c == ',' ? 1 : 0;
  EXPECT_EQ(columns, 1 + 36 + 18);
  int rows = 0;
  for (std::string line; std::getline(f, line);) ++rows;
  EXPECT_EQ(rows, 2000);  // 2 s at 1 kHz
  // A PNG, not an empty file: its signature and some size.
  std::ifstream p(png, std::ios::binary);
  char sig[8] = {};
  p.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  EXPECT_GT(std::filesystem::file_size(png), 20000U);
  std::filesystem::remove_all(dir);
}

/// What `boogie cpg` prints, read back as numbers.
struct CpgReport {
  std::array<double, 6> lag_deg{};
  std::array<double, 6> wanted_deg{};
  std::array<double, 6> duty{};
  double beta = -1.0;
  std::string verdict;  ///< the line that starts with "locked" or "not locked"
  bool complete = false;
};

/// The six numbers after `label` on the line that holds it, and what follows them.
bool read_six(const std::string& out, const std::string& label, std::array<double, 6>& v, std::string* rest = nullptr) {
  const auto at = out.find(label);
  if (at == std::string::npos) return false;
  std::istringstream line(out.substr(at + label.size(), out.find('\n', at) - at - label.size()));
  for (double& x : v) {
    if (!(line >> x)) return false;
  }
  if (rest) std::getline(line, *rest);
  return true;
}

CpgReport parse_report(const std::string& out) {
  CpgReport r;
  std::string rest;
  const bool numbers = read_six(out, "touchdown lag [deg]:", r.lag_deg) && read_six(out, "wanted        [deg]:", r.wanted_deg) &&
                       read_six(out, "duty factor:", r.duty, &rest) && std::sscanf(rest.c_str(), " (beta %lf)", &r.beta) == 1;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("locked", 0) == 0 || line.rfind("not locked", 0) == 0) r.verdict = line;
  }
  r.complete = numbers && !r.verdict.empty();
  return r;
}

double lag_error_deg(double measured_deg, double wanted_deg) {
  return 360.0 * std::abs(analysis::wrap_half((measured_deg - wanted_deg) / 360.0));
}

struct GaitSeed {
  const char* gait;
  int seed;
};

class CpgCliReports : public ::testing::TestWithParam<GaitSeed> {};

// The printed lags, duty factors and verdict are the truth of the run, at the controller's
// 250 Hz CPG stepping (each state held for four 1 ms ticks), float and fixed point alike.
TEST_P(CpgCliReports, LagsWithinThreeDegreesDutyFactorsNearBetaAndLocked) {
  const auto dir = fresh_dir(std::string("report-") + GetParam().gait + std::to_string(GetParam().seed));
  for (const char* number : {"float", "fixed"}) {
    const auto r = run_boogie(std::string("cpg --gait ") + GetParam().gait + " --seed " + std::to_string(GetParam().seed) +
                              " --number " + number + " --duration 16 --csv " + (dir / "t.csv").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const CpgReport report = parse_report(r.out);
    ASSERT_TRUE(report.complete) << r.out;
    for (std::size_t leg = 0; leg < 6; ++leg) {
      EXPECT_LT(lag_error_deg(report.lag_deg[leg], report.wanted_deg[leg]), 3.0) << number << " leg " << leg + 1 << "\n" << r.out;
      EXPECT_NEAR(report.duty[leg], report.beta, 0.02) << number << " leg " << leg + 1 << "\n" << r.out;
    }
    EXPECT_EQ(report.verdict.rfind("locked within 3 deg from t = ", 0), 0U) << number << "\n" << r.out;
  }
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(CpgCli, CpgCliReports,
                         ::testing::Values(GaitSeed{"tripod", 1}, GaitSeed{"tripod", 2}, GaitSeed{"tripod", 3}, GaitSeed{"ripple", 1},
                                           GaitSeed{"ripple", 2}, GaitSeed{"ripple", 3}, GaitSeed{"wave", 1}, GaitSeed{"wave", 2},
                                           GaitSeed{"wave", 3}),
                         [](const ::testing::TestParamInfo<GaitSeed>& p) { return std::string(p.param.gait) + std::to_string(p.param.seed); });

// Eq. 3.9 as printed does not lock the ripple gait (docs/ARCHITECTURE.md: 0 of 20 starts within 3 deg;
// the best is 41 deg off), and the report says so.
TEST(CpgCli, ThesisCouplingRippleReportsNotLocked) {
  const auto dir = fresh_dir("thesis-ripple");
  const auto r = run_boogie("cpg --gait ripple --coupling thesis --duration 16 --csv " + (dir / "t.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const CpgReport report = parse_report(r.out);
  ASSERT_TRUE(report.complete) << r.out;
  EXPECT_EQ(report.verdict.rfind("not locked", 0), 0U) << r.out;
  double worst_deg = 0.0;
  for (std::size_t leg = 0; leg < 6; ++leg) worst_deg = std::max(worst_deg, lag_error_deg(report.lag_deg[leg], report.wanted_deg[leg]));
  EXPECT_GT(worst_deg, 3.0) << r.out;
  std::filesystem::remove_all(dir);
}

// The printed numbers agree with tests/cli/cpg_csv_check.py, a separate analysis of the CSV the
// same run wrote (slope sign changes instead of parabola vertices, in Python).
TEST(CpgCli, PrintedLagsAndDutyFactorsAgreeWithAnIndependentAnalysisOfTheCsv) {
  const auto dir = fresh_dir("independent");
  for (const char* args : {"--gait wave --seed 5 --duration 20", "--gait ripple --seed 8 --duration 13 --number fixed",
                           "--gait tripod --seed 4 --duration 9", "--gait ripple --coupling thesis --seed 6 --duration 12"}) {
    const auto csv = dir / "t.csv";
    const auto r = run_boogie(std::string("cpg ") + args + " --csv " + csv.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const CpgReport report = parse_report(r.out);
    ASSERT_TRUE(report.complete) << r.out;
    const auto py = run_shell(std::string("/usr/bin/python3 ") + BOOGIE_CPG_CSV_CHECK + " " + csv.string());
    ASSERT_EQ(py.exit_code, 0) << py.err;
    std::array<double, 6> lag_deg{};
    std::array<double, 6> duty{};
    ASSERT_TRUE(read_six(py.out, "lag_deg", lag_deg) && read_six(py.out, "duty", duty)) << py.out;
    for (std::size_t leg = 0; leg < 6; ++leg) {
      // Measured: the two estimates differ by at most 0.1 deg and 0.001 (the printouts round to
      // 0.1 deg and 0.001); a staircase taken for peaks would be off by tens of degrees.
      EXPECT_LT(lag_error_deg(report.lag_deg[leg], lag_deg[leg]), 0.3) << args << " leg " << leg + 1 << "\n" << r.out << py.out;
      EXPECT_NEAR(report.duty[leg], duty[leg], 0.003) << args << " leg " << leg + 1 << "\n" << r.out << py.out;
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(CpgCli, SameSeedSameTrace) {
  const auto dir = fresh_dir("seed");
  ASSERT_EQ(run_boogie("cpg --gait ripple --duration 1 --seed 7 --quiet --csv " + (dir / "a.csv").string()).exit_code, 0);
  ASSERT_EQ(run_boogie("cpg --gait ripple --duration 1 --seed 7 --quiet --csv " + (dir / "b.csv").string()).exit_code, 0);
  ASSERT_EQ(run_boogie("cpg --gait ripple --duration 1 --seed 8 --quiet --csv " + (dir / "c.csv").string()).exit_code, 0);
  EXPECT_EQ(slurp(dir / "a.csv"), slurp(dir / "b.csv"));
  EXPECT_NE(slurp(dir / "a.csv"), slurp(dir / "c.csv"));
  std::filesystem::remove_all(dir);
}

class CpgCliRejects : public ::testing::TestWithParam<BadInput> {};

TEST_P(CpgCliRejects, WithOneLineNamingTheProblemAndKeepsExistingFiles) {
  const auto dir = fresh_dir("bad");
  expect_rejected(GetParam().args, "CSV", dir / "keep.csv", dir, dir / "keep.csv", GetParam().names);
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(
    CpgCli, CpgCliRejects,
    ::testing::Values(BadInput{"cpg --gait gallop --csv CSV", "gallop"}, BadInput{"cpg --duration -1 --csv CSV", "duration"},
                      BadInput{"cpg --csv /nonexistent-dir/x.csv", "/nonexistent-dir/x.csv"},
                      BadInput{"cpg --csv CSV --plot /nonexistent-dir/x.png", "/nonexistent-dir/x.png"},
                      BadInput{"cpg --coupling strong --csv CSV", "strong"}, BadInput{"cpg --mu 9 --csv CSV", "mu"},
                      BadInput{"cpg --gait tripod", "--csv"}, BadInput{"cpg --duration abc --csv CSV", "abc"},
                      BadInput{"walk-on-water", "walk-on-water"}));

TEST(CpgCli, HelpExplainsEveryOption) {
  const auto r = run_boogie("cpg --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* option : {"--gait", "--coupling", "--duration", "--seed", "--csv", "--plot", "--number"}) {
    EXPECT_NE(r.out.find(option), std::string::npos) << option;
  }
}

}  // namespace
}  // namespace boogie::test
