// `boogie sim` and `boogie fw` as two processes on one virtual bus, as a user runs them.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "boogie/telemetry/lcm_log.hpp"

#include "cli_runner.hpp"

namespace boogie::test {
namespace {

/// `boogie ARGS` started in the background, stdout to `out`; waited for by wait().
class Background {
 public:
  Background(const std::string& args, const std::filesystem::path& out) {
    pid_ = ::fork();
    if (pid_ == 0) {
      const std::string cmd = std::string(BOOGIE_EXE) + " " + args + " >" + out.string() + " 2>" + out.string() + ".err";
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  /// The exit status (blocks until the process ends: the test's own timeout bounds it).
  int wait() {
    int status = 0;
    if (pid_ <= 0 || ::waitpid(pid_, &status, 0) != pid_) return -1;
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  ~Background() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      wait();
    }
  }

 private:
  pid_t pid_ = -1;
};

/// summary.json without its bus line and the controller's torque (the firmware's own figures,
/// which a firmware process reports itself).
std::string metrics(const std::filesystem::path& summary) {
  std::istringstream in(slurp(summary));
  std::string line, kept;
  while (std::getline(in, line)) {
    if (line.rfind("  \"bus\":", 0) != 0 && line.rfind("  \"max_abs_controller_torque_Nm\":", 0) != 0) kept += line + "\n";
  }
  return kept;
}

// The firmware started first waits for the simulator's bus; the simulator waits for the
// firmware's heartbeat; the walk then gives the local bus walk's numbers to the last digit. Both
// sides by default: the firmware runs the shipped policy (the simulator places the robot as it
// starts), as `boogie walk` does.
/// A channel's events in an LCM log: (timestamp, payload) in order.
std::vector<std::pair<std::int64_t, std::string>> channel_events(const std::filesystem::path& path, const std::string& channel) {
  lcm::LogFile log(path.string(), "r");
  std::vector<std::pair<std::int64_t, std::string>> events;
  for (const lcm::LogEvent* e = log.good() ? log.readNextEvent() : nullptr; e != nullptr; e = log.readNextEvent()) {
    if (e->channel == channel) events.emplace_back(e->timestamp, std::string(static_cast<const char*>(e->data), static_cast<std::size_t>(e->datalen)));
  }
  return events;
}

TEST(SimAndFw, TwoProcessesWalkExactlyLikeTheLocalBus) {
  const auto dir = fresh_dir("simfw");
  const std::string bus = "simfw-" + std::to_string(::getpid());
  Background fw("fw --can virtual:" + bus + " --json --telemetry " + (dir / "fw.lcmlog").string(), dir / "fw.json");
  const CliResult sim = run_boogie("sim --can virtual:" + bus + " --duration 2 --no-plots --out " + (dir / "sim").string());
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  ASSERT_EQ(fw.wait(), 0) << slurp(dir / "fw.json.err");
  ASSERT_EQ(run_boogie("walk --duration 2 --no-plots --out " + (dir / "local").string()).exit_code, 0);
  const CliResult fixed = run_boogie("walk --policy none --duration 2 --no-plots --out " + (dir / "fixed").string());
  ASSERT_EQ(fixed.exit_code, 0);
  EXPECT_NE(metrics(dir / "fixed" / "summary.json"), metrics(dir / "local" / "summary.json"))
      << "the policy should make a difference, or the comparison shows nothing";
  EXPECT_EQ(metrics(dir / "sim" / "summary.json"), metrics(dir / "local" / "summary.json"));

  const std::string summary = slurp(dir / "sim" / "summary.json");
  EXPECT_NE(summary.find("\"firmware\": \"process\""), std::string::npos);
  EXPECT_NE(summary.find("\"safe_entries\": null"), std::string::npos);
  const std::string report = slurp(dir / "fw.json");
  EXPECT_NE(report.find("\"end\": \"bus_closed\""), std::string::npos) << report;
  EXPECT_NE(report.find("\"ticks\": 2000,"), std::string::npos) << report;
  EXPECT_NE(report.find("\"safe_entries\": 0,"), std::string::npos) << report;
  EXPECT_NE(report.find("\"rejected\": 0,"), std::string::npos) << report;
  EXPECT_NE(summary.find("\"max_abs_controller_torque_Nm\": null"), std::string::npos) << "the simulator cannot see a firmware process's controller";
  // What the plant sent is what the firmware heard.
  const auto field = [](const std::string& text, const std::string& key) {
    const auto at = text.find("\"" + key + "\": ");
    return at == std::string::npos ? std::string() : text.substr(at + key.size() + 4, text.find_first_of(",}", at) - at - key.size() - 4);
  };
  EXPECT_EQ(field(summary, "frames_from_plant"), field(report, "frames_heard"));
  EXPECT_EQ(field(summary, "frames_to_plant"), field(report, "frames_sent"));
  // The firmware process's own largest controller torque is the local bus walk's (the limit: 10 N m).
  const std::string local = slurp(dir / "local" / "summary.json");
  ASSERT_FALSE(field(report, "max_abs_controller_torque_Nm").empty()) << report;
  EXPECT_DOUBLE_EQ(std::stod(field(report, "max_abs_controller_torque_Nm")), std::stod(field(local, "max_abs_controller_torque_Nm")));
  // The firmware process's telemetry: its CPG every tick and each policy action, message for
  // message what the firmware of the local bus walk recorded.
  for (const char* channel : {telemetry::kCpgChannel, telemetry::kPolicyChannel}) {
    const auto from_fw = channel_events(dir / "fw.lcmlog", channel);
    EXPECT_EQ(from_fw.size(), std::string(channel) == telemetry::kCpgChannel ? 2000U : 40U) << channel;
    EXPECT_TRUE(from_fw == channel_events(dir / "local" / "telemetry.lcmlog", channel)) << channel;
  }
  std::filesystem::remove_all(dir);
}

// Three processes: the host (`boogie host`, a script in simulated time) turns the robot that
// `boogie fw` drives in `boogie sim`'s plant; the simulator, hearing a host, drops the yaw isdone.
TEST(SimAndFw, AHostProcessCommandsTheRobotOverTheBus) {
  const auto dir = fresh_dir("simfwhost");
  const std::string bus = "simfwhost-" + std::to_string(::getpid());
  { std::ofstream(dir / "turn.csv") << "t_s,vx_mps,wz_radps\n0,0,0.5\n"; }
  Background fw("fw --can virtual:" + bus + " --policy none --json", dir / "fw.json");
  Background host("host --can virtual:" + bus + " --commands " + (dir / "turn.csv").string(), dir / "host.txt");
  const CliResult sim = run_boogie("sim --can virtual:" + bus + " --policy none --duration 6 --no-plots --json --out " + (dir / "sim").string());
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  ASSERT_EQ(fw.wait(), 0) << slurp(dir / "fw.json.err");
  ASSERT_EQ(host.wait(), 0) << slurp(dir / "host.txt.err");
  const std::string summary = slurp(dir / "sim" / "summary.json");
  const auto at = summary.find("\"heading_change_rad\": ");
  ASSERT_NE(at, std::string::npos);
  const double heading = std::stod(summary.substr(at + 22));
  std::printf("[figure] boogie host turning the robot at 0.5 rad/s for 6 s: heading change %.2f rad\n", heading);
  EXPECT_GT(heading, 2.5);  // 0.5 rad/s for 6 s, less the start and the ramp
  EXPECT_LT(heading, 3.1);
  EXPECT_NE(summary.find("\"fell\": false"), std::string::npos);
  EXPECT_NE(summary.find("\"done_reason\": null"), std::string::npos) << "the yaw criterion must not end a commanded walk";
  // The host hears every SYNC from the one it first reads (it may join a few ticks late: the
  // simulator waits for the firmware, not for a host).
  const std::string said = slurp(dir / "host.txt");
  ASSERT_EQ(said.rfind("host: ", 0), 0U) << said << slurp(dir / "host.txt.err");
  const int ticks = std::stoi(said.substr(6));
  EXPECT_GT(ticks, 5000) << said;
  EXPECT_LE(ticks, 6000) << said;
  EXPECT_NE(slurp(dir / "fw.json").find("\"rejected\": 0,"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(SimAndFw, TheHostRejectsBadInputInOneLine) {
  for (const auto& [args, names] : {std::pair<std::string, std::string>{"host --command 0.5,0", "--command '0.5,0': vx 0.5 m/s is outside"},
                                    {"host", "give one of --command, --commands or --keyboard"},
                                    {"host --command 0,0 --keyboard", "give one of --command, --commands or --keyboard"},
                                    {"host --gait gallop --command 0,0", "unknown gait 'gallop'"},
                                    {"host --commands /nonexistent.csv", "/nonexistent.csv: cannot be read"},
                                    {"host --gravity jupiterish --command 0,0", "jupiterish"},
                                    {"host --can virtual:nobody-" + std::to_string(::getpid()) + " --wait-bus 0 --command 0,0", "no virtual bus 'nobody-"}}) {
    const CliResult r = run_boogie(args);
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_EQ(count_lines(r.err), 1) << args << ": " << r.err;
    EXPECT_NE(r.err.find(names), std::string::npos) << args << ": " << r.err;
  }
}

TEST(SimAndFw, ASimulatorWithoutFirmwareSaysWhatToStart) {
  const auto dir = fresh_dir("simalone");
  expect_rejected("sim --can virtual:alone-" + std::to_string(::getpid()) + " --wait-firmware 0.3 --duration 1 --out DIR", "DIR", dir, dir,
                  dir / "summary.json", "no firmware heartbeat on virtual:alone-");
  const CliResult r = run_boogie("sim --can virtual:alone2-" + std::to_string(::getpid()) + " --wait-firmware 0.3 --duration 1 --no-plots --out " +
                                 (dir / "x").string());
  EXPECT_NE(r.err.find("within 0.3 s: start `boogie fw`"), std::string::npos) << r.err;
  std::filesystem::remove_all(dir);
}

TEST(SimAndFw, FirmwareRejectsBadInputInOneLine) {
  for (const auto& [args, names] :
       {std::pair<std::string, std::string>{"fw --can tcp:vcan0", "expected socketcan:IFACE or virtual:NAME"},
        {"fw --can virtual:nobody-" + std::to_string(::getpid()) + " --wait-bus 0", "no virtual bus 'nobody-"},
        {"fw --gait gallop", "gallop"},
        {"fw --idle-exit -1", "--idle-exit"},
        {"fw --topology /nonexistent.json", "/nonexistent.json"},
        {"fw --policy /nonexistent.bqn", "/nonexistent.bqn: no such file"},
        {"fw --policy " + std::string(BOOGIE_SHIPPED_FLOAT_POLICY), "boogie export --policy"},
        {"fw --gait ripple --policy " + std::string(BOOGIE_DEFAULT_POLICY), "the tripod's lags"},
        {"fw --mu 0.5 --policy " + std::string(BOOGIE_DEFAULT_POLICY), "--mu and --theta-hk"}}) {
    const CliResult r = run_boogie(args);
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_EQ(count_lines(r.err), 1) << args << ": " << r.err;
    EXPECT_NE(r.err.find(names), std::string::npos) << args << ": " << r.err;
  }
}

TEST(SimAndFw, HelpExplainsTheHandshake) {
  const CliResult sim = run_boogie("sim --help");
  EXPECT_EQ(sim.exit_code, 0);
  EXPECT_NE(sim.out.find("boogie fw"), std::string::npos);
  EXPECT_NE(sim.out.find("--wait-firmware"), std::string::npos);
  const CliResult fw = run_boogie("fw --help");
  EXPECT_EQ(fw.exit_code, 0);
  for (const char* option : {"--can", "--topology", "--gait", "--gravity", "--idle-exit", "--wait-bus", "--policy", "heartbeat"}) {
    EXPECT_NE(fw.out.find(option), std::string::npos) << option;
  }
}

}  // namespace
}  // namespace boogie::test
