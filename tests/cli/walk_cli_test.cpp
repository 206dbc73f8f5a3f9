// `boogie walk` as a user runs it.
#include <filesystem>
#include <fstream>
#include <string>

#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "cli_runner.hpp"

namespace boogie::test {
namespace {

TEST(WalkCli, WritesSummaryTraceAndPlotsAndRepeatsByteForByte) {
  const auto dir = fresh_dir("walk");
  const auto a = dir / "a";
  const auto b = dir / "b";
  const auto r = run_boogie("walk --gait tripod --duration 2 --out " + a.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(run_boogie("walk --gait tripod --duration 2 --out " + b.string()).exit_code, 0);
  const std::string summary = slurp(a / "summary.json");
  for (const char* field : {"\"distance_m\"", "\"mean_forward_velocity_mps\"", "\"lateral_drift_m\"", "\"heading_change_rad\"",
                            "\"cg_height_min_m\"", "\"cg_height_max_m\"", "\"max_abs_roll_rad\"", "\"max_abs_pitch_rad\"",
                            "\"duty_factor\"", "\"stance_legs_min\"", "\"max_abs_torque_Nm\"", "\"fell\": false",
                            "\"done_reason\": null", "\"sim_time_s\": 2", "\"wall_time_s\"", "\"real_time_factor\""}) {
    EXPECT_NE(summary.find(field), std::string::npos) << field;
  }
  EXPECT_EQ(summary, slurp(b / "summary.json"));
  EXPECT_EQ(slurp(a / "trace.csv"), slurp(b / "trace.csv"));
  EXPECT_EQ(slurp(a / "telemetry.lcmlog"), slurp(b / "telemetry.lcmlog"));  // stamped with simulated time
  std::ifstream csv(a / "trace.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("t_s,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad,q_L1_hip_rad", 0), 0U);
  for (const char* png : {"cg.png", "footfall.png", "tracking.png"}) {
    EXPECT_GT(std::filesystem::file_size(a / png), 10000U) << png;
  }
  EXPECT_NE(r.out.find("no fall"), std::string::npos) << r.out;
  std::filesystem::remove_all(dir);
}

TEST(WalkCli, JsonPrintsTheSummary) {
  const auto dir = fresh_dir("walkjson");
  const auto r = run_boogie("walk --controller validation --duration 1 --no-plots --json --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("{", 0), 0U);
  EXPECT_NE(r.out.find("\"real_time_factor\": "), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(WalkCli, HelpExplainsEveryOption) {
  const auto r = run_boogie("walk --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* option : {"--gait", "--duration", "--gravity", "--terrain", "--seed", "--out", "--json", "--controller",
                             "--sensor-noise", "--timing"}) {
    EXPECT_NE(r.out.find(option), std::string::npos) << option;
  }
}

class WalkCliRejects : public ::testing::TestWithParam<BadInput> {};

TEST_P(WalkCliRejects, WithOneLineAndLeavesNothingHalfWritten) {
  const auto dir = fresh_dir("walkbad");
  expect_rejected(GetParam().args, "DIR", dir, dir, dir / "summary.json", GetParam().names);
  std::filesystem::remove_all(dir);
}

// This machine's kernel has no CAN: the message says what to do instead.
TEST(WalkCli, WithoutKernelCanSocketCanIsRefusedWithAHint) {
  const int fd = ::socket(29 /* PF_CAN */, SOCK_RAW, 1 /* CAN_RAW */);
  if (fd >= 0) {
    ::close(fd);
    GTEST_SKIP() << "this kernel has CAN";
  }
  const auto dir = fresh_dir("walknocan");
  expect_rejected("walk --duration 1 --can socketcan:vcan0 --out DIR", "DIR", dir, dir, dir / "summary.json",
                  "no CAN support in this kernel: use --can virtual:NAME");
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(
    WalkCli, WalkCliRejects,
    ::testing::Values(BadInput{"walk --gait gallop --out DIR", "gallop"}, BadInput{"walk --terrain lava --out DIR", "lava"},
                      BadInput{"walk --gravity jupiterish --out DIR", "jupiterish"},
                      BadInput{"walk --gravity 20 --out DIR", "gravity 20 m/s^2 scales the default controller"},
                      BadInput{"walk --bus pigeon --out DIR", "unknown --bus 'pigeon'"},
                      BadInput{"walk --can tcp:vcan0 --out DIR", "expected socketcan:IFACE or virtual:NAME"},
                      BadInput{"walk --topology /nonexistent.json --out DIR", "/nonexistent.json"},
                      BadInput{"walk --duration -3 --out DIR", "duration"},
                      BadInput{"walk --controller magic --out DIR", "magic"},
                      BadInput{"walk --duration 1 --out DIR/summary.json", "not a directory"},
                      BadInput{"walk --duration 1 --out /proc/boogie-cannot-be-here", "/proc/boogie-cannot-be-here"}));

}  // namespace
}  // namespace boogie::test
