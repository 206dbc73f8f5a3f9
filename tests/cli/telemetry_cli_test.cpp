// The telemetry a walk writes: an LCM log (DIR/telemetry.lcmlog) that LCM's own tools read.
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "boogie/telemetry/lcm_log.hpp"
#include "boogie_lcm/joint_states_t.hpp"
#include "boogie_lcm/trunk_state_t.hpp"
#include "cli_runner.hpp"

namespace boogie::test {
namespace {

/// Messages per channel in an LCM log, read with LCM's own reader.
std::map<std::string, int> count_log(const std::filesystem::path& path) {
  lcm::LogFile log(path.string(), "r");
  std::map<std::string, int> n;
  if (!log.good()) return n;
  for (const lcm::LogEvent* e = log.readNextEvent(); e != nullptr; e = log.readNextEvent()) ++n[e->channel];
  return n;
}

/// Runs `script` under `sh` in a new network namespace (only a loopback, no route out) and
/// returns its standard output.
std::string in_private_network(const std::string& script) {
  const std::string cmd = "unshare -n sh -c '" + script + "'";
  std::unique_ptr<FILE, int (*)(FILE*)> p(::popen(cmd.c_str(), "r"), ::pclose);
  std::string out;
  std::array<char, 256> buf{};
  while (p && std::fgets(buf.data(), buf.size(), p.get()) != nullptr) out += buf.data();
  return out;
}

// A 0.5 s walk over the virtual bus: per tick its trunk, joints and torques, then each bus's
// statistics. lcm-logplayer replays the log over UDP multicast to a subscriber; both run in a
// private network namespace with multicast routed to its loopback, so nothing leaves it.
TEST(Telemetry, TheWalksLcmLogReplaysEveryMessageToASubscriberInAPrivateNetwork) {
  const auto dir = fresh_dir("telemetry");
  const CliResult walk = run_boogie("walk --duration 0.5 --no-plots --out " + dir.string());
  ASSERT_EQ(walk.exit_code, 0) << walk.err;
  const std::filesystem::path log = dir / "telemetry.lcmlog";
  const std::map<std::string, int> n = count_log(log);
  EXPECT_EQ(n.at(telemetry::kTrunkChannel), 500);
  EXPECT_EQ(n.at(telemetry::kJointsChannel), 500);
  EXPECT_EQ(n.at(telemetry::kCommandsChannel), 500);
  EXPECT_EQ(n.at(telemetry::kBusChannel), 3);  // the default topology's three buses
  int total = 0;
  for (const auto& [channel, count] : n) total += count;
  EXPECT_FALSE(std::filesystem::exists(dir / "telemetry.lcmlog.tmp"));
  // The messages decode with the generated types: the first tick's trunk stands at its height,
  // the joints near the standing pose (ankle −90°).
  {
    lcm::LogFile reader(log.string(), "r");
    bool trunk_seen = false, joints_seen = false;
    for (const lcm::LogEvent* e = reader.readNextEvent(); e != nullptr && !(trunk_seen && joints_seen); e = reader.readNextEvent()) {
      if (e->channel == telemetry::kTrunkChannel && !trunk_seen) {
        boogie_lcm::trunk_state_t m;
        ASSERT_GT(m.decode(e->data, 0, e->datalen), 0);
        EXPECT_EQ(m.utime, e->timestamp);
        EXPECT_GT(m.position_m[2], 0.05);
        EXPECT_LT(m.position_m[2], 0.12);
        trunk_seen = true;
      } else if (e->channel == telemetry::kJointsChannel && !joints_seen) {
        boogie_lcm::joint_states_t m;
        ASSERT_GT(m.decode(e->data, 0, e->datalen), 0);
        EXPECT_NEAR(m.q_rad[2], -1.5708, 0.1);
        joints_seen = true;
      }
    }
    EXPECT_TRUE(trunk_seen && joints_seen);
  }

  const std::string url = "udpm://239.255.76.67:7667?ttl=0";
  const std::string fifo = (dir / "ready").string();
  // The subscriber says "ready" once it listens (read from a fifo: no sleep), then the player
  // plays the log at a fifth of its speed (UDP drops what a receiver starved of the CPU cannot
  // buffer: at full speed, with the whole suite beside it, 2 of 1,503 were lost once); the
  // subscriber ends when every message has come (or after 30 s).
  const std::string script = "set -e; ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo; "
                             "mkfifo " + fifo + "; " + BOOGIE_LCM_COUNT + " \"" + url + "\" " + std::to_string(total) +
                             " 30 > " + fifo + " & exec 3< " + fifo + "; read -r ready <&3; "
                             "lcm-logplayer -s 0.2 -l \"" + url + "\" " + log.string() + " > /dev/null; read -r got <&3; wait; echo $ready $got";
  const std::string out = in_private_network(script);
  ASSERT_EQ(out, "ready " + std::to_string(total) + "\n") << "log holds " << total;
  std::printf("[figure] telemetry of a 0.5 s walk: %d LCM messages, all replayed by lcm-logplayer to a subscriber\n", total);
  std::filesystem::remove_all(dir);
}

/// Lines in a file.
std::size_t file_lines(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

// `boogie log` turns a run's LCM log into a CSV per channel and its candump logs into a CSV
// each: a row per message or frame, under a header.
TEST(LogCli, ConvertsTheTelemetryAndTheCandumpLogsToCsv) {
  const auto dir = fresh_dir("logcli");
  ASSERT_EQ(run_boogie("walk --duration 0.5 --no-plots --out " + dir.string()).exit_code, 0);
  const CliResult r = run_boogie("log " + (dir / "telemetry.lcmlog").string() + " " + (dir / "can0.log").string() + " --out " +
                                 (dir / "csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(file_lines(dir / "csv" / "BOOGIE_TRUNK.csv"), 501U);  // header + 500 ticks
  EXPECT_EQ(file_lines(dir / "csv" / "BOOGIE_JOINTS.csv"), 501U);
  EXPECT_EQ(file_lines(dir / "csv" / "BOOGIE_BUS.csv"), 4U);
  std::ifstream trunk(dir / "csv" / "BOOGIE_TRUNK.csv");
  std::string header;
  std::getline(trunk, header);
  EXPECT_EQ(header.rfind("utime_us,x_m,y_m,z_m,roll_rad", 0), 0U) << header;
  EXPECT_EQ(file_lines(dir / "csv" / "can0.csv"), file_lines(dir / "can0.log") + 1);
  std::ifstream can0(dir / "csv" / "can0.csv");
  std::getline(can0, header);
  EXPECT_EQ(header, "time_s,interface,id_hex,fd,length,data_hex");

  // Bad input: one line, a non-zero exit, nothing written.
  std::ofstream(dir / "junk.log") << "not a log\n";
  for (const auto& [args, names] : {std::pair<std::string, std::string>{"log /nonexistent.lcmlog", "/nonexistent.lcmlog"},
                                    {"log " + (dir / "junk.log").string() + " --out " + (dir / "junk").string(), "not a candump log line"},
                                    {"log " + (dir / "can0.log").string() + " --out " + (dir / "can0.log").string(), "not a directory"}}) {
    const CliResult bad = run_boogie(args);
    EXPECT_NE(bad.exit_code, 0) << args;
    EXPECT_EQ(count_lines(bad.err), 1) << args << ": " << bad.err;
    EXPECT_NE(bad.err.find(names), std::string::npos) << args << ": " << bad.err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "junk" / "junk.csv"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace boogie::test
