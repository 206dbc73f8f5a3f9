// `boogie walk` as a user runs it.
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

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
                            "\"duty_factor\"", "\"stance_legs_min\"", "\"max_abs_torque_Nm\"", "\"max_abs_controller_torque_Nm\"",
                            "\"max_abs_command_torque_Nm\"", "\"touchdowns_per_cycle\"", "\"contact_chatter\"", "\"fell\": false",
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
                             "--sensor-noise", "--timing", "--reflex", "--physics"}) {
    EXPECT_NE(r.out.find(option), std::string::npos) << option;
  }
}

TEST(WalkCli, TheSummaryNamesTheReflexesTheFirmwareRan) {
  const auto dir = fresh_dir("walkreflex");
  const auto reflex_of = [&](const std::string& args) {
    const auto r = run_boogie("walk --policy none --duration 0.2 " + args + " --out " + dir.string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const std::string summary = slurp(dir / "summary.json");
    const std::size_t at = summary.find("\"reflex\": \"");
    if (at == std::string::npos) return std::string("(none)");
    const std::size_t from = at + 11;
    return summary.substr(from, summary.find('"', from) - from);
  };
  EXPECT_EQ(reflex_of(""), "level:3,max:12,lift:10,early:2");  // the default preset's
  EXPECT_EQ(reflex_of("--reflex off"), "off");
  EXPECT_EQ(reflex_of("--reflex hold:4,level:2,nose-up:1,max:10"), "hold:4,level:2,nose-up:1,max:10");
  EXPECT_EQ(reflex_of("--reflex lift:6,early:3"), "max:12,lift:6,early:3");
  EXPECT_EQ(reflex_of("--preset thesis"), "off");
  std::filesystem::remove_all(dir);
}

// summary.json names the engine that stepped the walk (issue 23), and `sim` takes --physics too.
TEST(WalkCli, TheSummaryNamesThePhysicsEngine) {
  const auto dir = fresh_dir("walkphysics");
  for (const char* physics : {"ode", "mujoco"}) {
    const auto r = run_boogie(std::string("walk --policy none --duration 0.2 --physics ") + physics + " --out " + dir.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(slurp(dir / "summary.json").find(std::string("\"physics\": \"") + physics + "\""), std::string::npos) << physics;
  }
  EXPECT_NE(run_boogie("sim --help").out.find("--physics"), std::string::npos);
  std::filesystem::remove_all(dir);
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
    ::testing::Values(BadInput{"walk --gait gallop --out DIR", "gallop"}, BadInput{"walk --terrain lava --out DIR", "terrain 'lava': unknown"},
                      BadInput{"walk --physics bullet --out DIR", "unknown --physics 'bullet' (ode or mujoco)"},
                      BadInput{"sim --physics both --out DIR", "unknown --physics 'both' (ode or mujoco)"},
                      BadInput{"walk --physics mujoco --stepper quick --out DIR", "--foot and --stepper are ODE's"},
                      BadInput{"walk --terrain rough:-1 --out DIR", "terrain 'rough:-1': the height must be in (0, 0.1] metres"},
                      BadInput{"walk --terrain steps:abc --out DIR", "terrain 'steps:abc': steps needs its height"},
                      BadInput{"walk --terrain slope:95 --out DIR", "terrain 'slope:95': the angle must be within +-30 degrees"},
                      BadInput{"walk --servo xm540:20 --out DIR", "--servo 'xm540:20': the voltage must be a number in [11.1, 14.8]"},
                      BadInput{"walk --servo hydraulic --out DIR", "unknown --servo 'hydraulic' (ideal or xm540[:VOLTS])"},
                      BadInput{"walk --latency-ms 60 --out DIR", "--latency-ms must be in [0, 50]"},
                      BadInput{"walk --payload -0.1 --out DIR", "--payload must be in [0, 2]"},
                      BadInput{"walk --strength 3 --out DIR", "--strength must be in [0.5, 1.5]"},
                      BadInput{"walk --friction 0 --out DIR", "--friction must be in [0.1, 2]"},
                      BadInput{"walk --push 5 --out DIR", "--push '5': expected N@T"},
                      BadInput{"walk --reflex level:abc --out DIR", "--reflex 'level:abc': expected off, on, preset or hold:DEG"},
                      BadInput{"walk --reflex jump:1 --out DIR", "--reflex 'jump:1': unknown key 'jump' (hold, level, nose-up, max, lift, early)"},
                      BadInput{"walk --reflex lift:20 --out DIR", "--reflex 'lift:20': hold and max must be in [0, 30] deg, level in [0, 100] per s, early in (0, 30] deg, lift in [0, 16] deg"},
                      BadInput{"walk --reflex max:45 --out DIR", "--reflex 'max:45': hold and max must be in [0, 30] deg"},
                      BadInput{"walk --gravity jupiterish --out DIR", "jupiterish"},
                      BadInput{"walk --gravity 20 --out DIR", "gravity 20 m/s^2 scales the default controller"},
                      BadInput{"walk --bus can --out DIR", "were not expected: can --bus"},
                      BadInput{"walk --can tcp:vcan0 --out DIR", "expected socketcan:IFACE or virtual:NAME"},
                      BadInput{"walk --topology /nonexistent.json --out DIR", "/nonexistent.json"},
                      BadInput{"walk --duration -3 --out DIR", "duration"},
                      BadInput{"walk --controller magic --out DIR", "magic"},
                      BadInput{"walk --duration 1 --out DIR/summary.json", "not a directory"},
                      BadInput{"walk --duration 1 --out /proc/boogie-cannot-be-here", "/proc/boogie-cannot-be-here"},
                      BadInput{"walk --faults loss=1.5 --out DIR", "--faults loss: must be in [0, 1], got 1.5"},
                      BadInput{"walk --faults drop=0.1 --out DIR", "unknown fault 'drop'"},
                      BadInput{"walk --faults bus-off=can9@1+0.1 --out DIR", "--faults bus-off: unknown bus 'can9' (can0, can1, can2, or an index)"},
                      BadInput{"walk --faults loss=0.1 --can local --out DIR", "--faults needs a virtual bus or SocketCAN"},
                      BadInput{"walk --faults loss=0.1 --mode real-time --out DIR", "--faults needs --mode lock-step"},
                      BadInput{"walk --faults loss=0.1 --can socketcan:vcan0 --out DIR", "--faults on SocketCAN goes through a proxy"},
                      BadInput{"walk --firmware-can vcan0 --out DIR", "bad --firmware-can 'vcan0'"},
                      BadInput{"walk --can local --mode real-time --out DIR", "--mode real-time needs a virtual bus or SocketCAN"},
                      BadInput{"walk --can local --firmware-can virtual:x --out DIR", "--firmware-can needs a virtual bus or SocketCAN"},
                      BadInput{"sim --can local --out DIR", "bad --can 'local'"},
                      BadInput{"walk --firmware-can virtual:x --mode real-time --out DIR", "--firmware-can needs --mode lock-step"},
                      BadInput{"walk --command 0.5,0 --out DIR", "--command '0.5,0': vx 0.5 m/s is outside [-0.15, 0.35]"},
                      BadInput{"walk --command=0.1,2 --out DIR", "--command '0.1,2': wz 2 rad/s is outside"},
                      BadInput{"walk --command fast --out DIR", "--command 'fast': expected VX,WZ"},
                      BadInput{"walk --command 0.1,0 --mission /dev/null --out DIR", "--command, --commands and --mission are alternatives"},
                      BadInput{"walk --commands /nonexistent.csv --out DIR", "/nonexistent.csv: cannot be read"},
                      BadInput{"walk --mission /dev/null --out DIR", "/dev/null: no waypoints"},
                      BadInput{"walk --controller validation --command 0.1,0 --out DIR", "the validation gait takes no commands"}));

// A script with a bad row, an out-of-range command or an unknown mode: one line naming the file,
// the line and the problem, and nothing run.
TEST(WalkCli, ABadScriptIsRefusedWithOneLineNamingTheRow) {
  const auto scripts = fresh_dir("walkscripts");
  struct Bad {
    const char* text;
    const char* names;
  };
  const Bad bad[] = {
      {"t_s,vx_mps,wz_radps\n0,0.1,0\n1,0.1\n", ":3: expected 3 fields, got 2"},
      {"t_s,vx_mps,wz_radps\n0,0.1,0\n1,0.4,0\n", ":3: vx 0.4 m/s is outside [-0.15, 0.35]"},
      {"t_s,vx_mps,wz_radps,mode\n0,0.1,0,walk\n1,0,0,jump\n", ":3: unknown mode 'jump'"},
      {"t_s,vx_mps,wz_radps\n0,0.1,0\n0,0.2,0\n", ":3: t_s 0 must be >= 0 and later than the row before"},
      {"t_s,vx_mps,wz_radps\n0,0.1,abc\n", ":2: '0,0.1,abc' is not three numbers"},
      {"time,vx,wz\n0,0.1,0\n", ":1: expected the header t_s,vx_mps,wz_radps"},
  };
  int n = 0;
  for (const Bad& b : bad) {
    const auto file = scripts / ("bad" + std::to_string(n++) + ".csv");
    { std::ofstream(file) << b.text; }
    const auto dir = fresh_dir("walkbadscript");
    expect_rejected("walk --commands " + file.string() + " --out DIR", "DIR", dir, dir, dir / "summary.json", file.string() + b.names);
    std::filesystem::remove_all(dir);
  }
  std::filesystem::remove_all(scripts);
}

// `--faults` on the command line: the summary counts what each bus injected and lists the
// firmware's state changes; the same command gives the same file.
TEST(WalkCli, FaultsAreInjectedAndCountedInTheSummary) {
  const auto a = fresh_dir("walkfaults-a");
  const auto b = fresh_dir("walkfaults-b");
  const std::string args = "walk --duration 1.5 --no-plots --faults loss=0.05,corrupt=0.01,bus-off=can2@1+0.05,seed=4 --out ";
  const auto r = run_boogie(args + a.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(run_boogie(args + b.string()).exit_code, 0);
  const std::string summary = slurp(a / "summary.json");
  EXPECT_EQ(summary, slurp(b / "summary.json"));
  EXPECT_NE(summary.find("\"faults\": {\"lost\": "), std::string::npos);
  EXPECT_EQ(summary.find("\"lost\": 0,"), std::string::npos) << "every bus lost frames";
  EXPECT_NE(summary.find("\"firmware_states\": [["), std::string::npos);
  EXPECT_NE(summary.find("\"safe\"]"), std::string::npos) << "the bus-off made it SAFE";
  EXPECT_NE(r.out.find("faults injected"), std::string::npos) << r.out;
  // The firmware on buses of its own, the faults injected by the proxy node between them and
  // the plant's: the same walk (only the bus section, which says so, differs).
  const auto c = fresh_dir("walkfaults-proxy");
  const std::string pid = std::to_string(::getpid());
  const auto p = run_boogie(args + c.string() + " --can virtual:cli-plant-" + pid + " --firmware-can virtual:cli-fw-" + pid);
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const std::string proxied = slurp(c / "summary.json");
  EXPECT_EQ(proxied.substr(0, proxied.find("\"bus\": ")), summary.substr(0, summary.find("\"bus\": ")));
  EXPECT_NE(proxied.find("\"proxy\": true"), std::string::npos);
  EXPECT_NE(p.out.find("the firmware behind a proxy"), std::string::npos) << p.out;
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
  std::filesystem::remove_all(c);
}

}  // namespace
}  // namespace boogie::test

namespace boogie::test {
namespace {

/// Lines of a text file.
std::vector<std::string> lines_of(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// SIGTERM (or SIGINT) ends a walk after the tick it is in, with every output complete up to it:
// the summary says so, the trace, the LCM log and each bus's candump log hold the same ticks and
// read to their ends, no temporary is left, and the exit is 128 + the signal.
TEST(WalkCli, ASignalEndsTheWalkWithEveryLogCompleteUpToItsLastTick) {
  for (const int sig : {SIGTERM, SIGINT}) {
    const auto dir = fresh_dir("walksignal");
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      const std::string cmd = std::string("exec ") + BOOGIE_EXE + " walk --duration 100 --out " + dir.string() + " >/dev/null 2>&1";
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    // The walk is under way once its telemetry has reached the temporary log (buffered: 4 KiB at a time).
    const auto log_tmp = dir / "telemetry.lcmlog.tmp";
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    const auto logged = [&] {
      std::error_code ec;
      const auto size = std::filesystem::file_size(log_tmp, ec);
      return ec ? 0 : size;
    };
    while (logged() < 100000 && std::chrono::steady_clock::now() < give_up) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_EQ(::kill(pid, sig), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 128 + sig);

    EXPECT_NE(slurp(dir / "summary.json").find("\"done_reason\": \"interrupted\""), std::string::npos);
    const std::size_t ticks = lines_of(dir / "trace.csv").size() - 1;
    EXPECT_GT(ticks, 50U);
    EXPECT_LT(ticks, 100000U);
    lcm::LogFile log((dir / "telemetry.lcmlog").string(), "r");
    ASSERT_TRUE(log.good());
    std::size_t trunk = 0;
    for (const lcm::LogEvent* e = log.readNextEvent(); e != nullptr; e = log.readNextEvent()) trunk += e->channel == "BOOGIE_TRUNK" ? 1U : 0U;
    EXPECT_EQ(trunk, ticks);
    for (const char* bus : {"can0.log", "can1.log", "can2.log"}) {
      const std::vector<std::string> frames = lines_of(dir / bus);
      EXPECT_GT(frames.size(), ticks) << bus;  // at least a SYNC a tick
      for (const std::string& line : frames) {
        ASSERT_TRUE(line.size() > 20 && line[0] == '(' && line.find(") can") != std::string::npos && line.find('#') != std::string::npos)
            << bus << ": '" << line << "'";
      }
    }
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
    }
    std::filesystem::remove_all(dir);
  }
}

}  // namespace
}  // namespace boogie::test
