// `boogie cpg` as a user runs it.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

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
  EXPECT_NE(r.out.find("locked within 3 deg"), std::string::npos) << r.out;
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
