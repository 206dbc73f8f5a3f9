// The telemetry a walk writes: an LCM log (DIR/telemetry.lcmlog) that LCM's own tools read.
#include <unistd.h>

#include <algorithm>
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
#include "boogie_lcm/host_command_t.hpp"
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
/// The subscriber's socket buffer (LCM's recv_buf_size, up to the kernel's rmem_max): a walk that
/// cannot keep real time (under ASan, or on a loaded machine) sends as fast as it runs, and the
/// default 208 KiB (about 160 of its datagrams) dropped up to a fifth of a 0.3 s walk's 1,210
/// messages when the subscriber lost the CPU for a moment.
constexpr const char* kSubscriberBuffer = "&recv_buf_size=4194304";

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
  EXPECT_EQ(n.at(telemetry::kCpgChannel), 500);    // the firmware runs in this process: its CPG every tick
  EXPECT_EQ(n.at(telemetry::kPolicyChannel), 10);  // the shipped policy, 20 Hz: an action at ticks 9, 59, ..., 459
  EXPECT_EQ(n.at(telemetry::kRewardChannel), 9);   // eq. 4.1 every 50 ms of the trace after its first tick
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
        EXPECT_NEAR(m.position_m[2], 0.0830, 0.001);  // measured 0.08300 m after the first tick
        trunk_seen = true;
      } else if (e->channel == telemetry::kJointsChannel && !joints_seen) {
        boogie_lcm::joint_states_t m;
        ASSERT_GT(m.decode(e->data, 0, e->datalen), 0);
        EXPECT_NEAR(m.q_rad[2], -1.5708, 0.001);  // measured −1.57082 rad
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
                             "mkfifo " + fifo + "; " + BOOGIE_LCM_COUNT + " \"" + url + kSubscriberBuffer + "\" " + std::to_string(total) +
                             " 30 > " + fifo + " & exec 3< " + fifo + "; read -r ready <&3; "
                             "lcm-logplayer -s 0.2 -l \"" + url + "\" " + log.string() + " > /dev/null; read -r got <&3; wait; echo $ready $got";
  const std::string out = in_private_network(script);
  ASSERT_EQ(out, "ready " + std::to_string(total) + "\n") << "log holds " << total;
  std::printf("[figure] telemetry of a 0.5 s walk: %d LCM messages, all replayed by lcm-logplayer to a subscriber\n", total);
  std::filesystem::remove_all(dir);
}

// Live telemetry: a walk paced by the wall clock sends every message as it is made to a subscriber
// (both in a private network namespace), and the log it writes beside holds the same count. A URL
// that could leave the host is refused before anything runs.
TEST(Telemetry, AWalkSendsItLiveToASubscriberInAPrivateNetwork) {
  const auto dir = fresh_dir("telemetry-live");
  const std::string url = "udpm://239.255.76.67:7667?ttl=0";
  const std::string fifo = (dir / "ready").string();
  const std::string boogie = BOOGIE_EXE;
  // 0.3 s in real time: 300 ticks of trunk, joints, commands and CPG (a tick whose commands miss
  // their deadline has no CPG of its own), 6 policy actions, 5 reward steps; last, the three
  // buses' statistics, which end the subscriber's count (or 30 s).
  const std::string script = "set -e; ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo; "
                             "mkfifo " + fifo + "; " + BOOGIE_LCM_COUNT + " \"" + url + kSubscriberBuffer + "\" 3 30 " + telemetry::kBusChannel + " > " + fifo +
                             " & exec 3< " + fifo + "; read -r ready <&3; " + boogie + " walk --mode real-time --duration 0.3 --no-plots --lcm-live \"" +
                             url + "\" --out " + dir.string() + " > /dev/null; read -r got <&3; wait; echo $ready $got";
  const std::string out = in_private_network(script);
  const std::map<std::string, int> n = count_log(dir / "telemetry.lcmlog");
  int total = 0;
  for (const auto& [channel, count] : n) total += count;
  EXPECT_EQ(n.at(telemetry::kTrunkChannel), 300);
  EXPECT_GE(n.at(telemetry::kCpgChannel), 290);
  EXPECT_EQ(n.at(telemetry::kBusChannel), 3);
  ASSERT_EQ(out, "ready " + std::to_string(total) + "\n") << "the log holds " << total;
  std::printf("[figure] live telemetry of a 0.3 s real-time walk: %d LCM messages, all received\n", total);

  for (const char* bad : {"udpm://239.255.76.67:7667", "udpm://239.255.76.67:7667?ttl=1", "tcpq://127.0.0.1:7700"}) {
    const CliResult r = run_boogie(std::string("walk --duration 0.1 --no-plots --lcm-live ") + bad + " --out " + (dir / "bad").string());
    EXPECT_NE(r.exit_code, 0) << bad;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("--lcm-live"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "bad")) << bad;
  }
  std::filesystem::remove_all(dir);
}

/// Whether a gnuplot SVG draws data: a curve of at least `at_least` segments, or as many point marks.
bool svg_draws_data(const std::string& svg, std::size_t at_least = 20) {
  std::size_t longest = 0;
  for (std::size_t at = svg.find(" d='M"); at != std::string::npos; at = svg.find(" d='M", at + 1)) {
    const std::size_t end = svg.find('\'', at + 4);
    std::size_t segments = 0;
    for (std::size_t k = at + 4; k < end; ++k) segments += svg[k] == 'L' ? 1U : 0U;
    longest = std::max(longest, segments);
  }
  std::size_t marks = 0;
  for (std::size_t at = svg.find("<use xlink:href='#gpPt"); at != std::string::npos; at = svg.find("<use xlink:href='#gpPt", at + 1)) ++marks;
  return longest >= at_least || marks >= at_least;
}

// `boogie plot` on a training run: every figure, as PNG and SVG, each drawing data, and an
// index.html linking them. On a wave walk the CPG figure is the wave's (thesis fig. 3.13).
TEST(PlotCli, DrawsEveryFigureOfATrainingRunAndNoneIsEmpty) {
  const auto dir = fresh_dir("plotcli");
  const CliResult train = run_boogie("train --episodes 2 --out " + (dir / "train").string());
  ASSERT_EQ(train.exit_code, 0) << train.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "train" / "training.svg"));  // train draws its curve itself
  const CliResult r = run_boogie("plot " + (dir / "train").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string index = slurp(dir / "train" / "index.html");
  for (const char* stem : {"cpg", "limb", "tracking", "cg", "footfall", "reward", "policy", "training"}) {
    const std::filesystem::path png = dir / "train" / (std::string(stem) + ".png");
    ASSERT_TRUE(std::filesystem::exists(png)) << stem;
    EXPECT_GT(std::filesystem::file_size(png), 10000U) << stem;
    // Time series of a 10 s episode, or one mark per training episode.
    const std::size_t marks = std::string(stem) == "training" ? 2 : 20;
    EXPECT_TRUE(svg_draws_data(slurp(dir / "train" / (std::string(stem) + ".svg")), marks)) << stem << ".svg draws no data";
    EXPECT_NE(index.find("src=\"" + std::string(stem) + ".png\""), std::string::npos) << stem;
  }
  EXPECT_EQ(index.find("Not drawn"), std::string::npos);
  EXPECT_NE(slurp(dir / "train" / "reward.svg").find("training reward"), std::string::npos);  // the environment's, with shaping

  ASSERT_EQ(run_boogie("walk --gait wave --duration 2 --no-plots --out " + (dir / "wave").string()).exit_code, 0);
  const CliResult wave = run_boogie("plot " + (dir / "wave" / "telemetry.lcmlog").string() + " --out " + (dir / "wave-plots").string());
  ASSERT_EQ(wave.exit_code, 0) << wave.err;
  const std::string cpg = slurp(dir / "wave-plots" / "cpg.svg");
  EXPECT_NE(cpg.find("wave gait"), std::string::npos);
  EXPECT_NE(cpg.find("3.13"), std::string::npos);
  EXPECT_TRUE(svg_draws_data(cpg));
  EXPECT_NE(wave.out.find("not drawn: training"), std::string::npos) << wave.out;  // a walk has no training curve
  EXPECT_FALSE(std::filesystem::exists(dir / "wave-plots" / "policy.png"));       // nor, in the wave, a policy

  for (const std::string& bad : {std::string("plot /nonexistent"), "plot " + (dir / "wave" / "summary.json").string()}) {
    const CliResult b = run_boogie(bad);
    EXPECT_NE(b.exit_code, 0) << bad;
    EXPECT_EQ(count_lines(b.err), 1) << b.err;
  }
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
  // An FD frame without its flags digit (found by tests/fuzz/fuzz_candump: std::out_of_range escaped).
  std::ofstream(dir / "noflags.log") << "(1.000000) can0 010##\n";
  for (const auto& [args, names] : {std::pair<std::string, std::string>{"log /nonexistent.lcmlog", "/nonexistent.lcmlog"},
                                    {"log " + (dir / "junk.log").string() + " --out " + (dir / "junk").string(), "not a candump log line"},
                                    {"log " + (dir / "noflags.log").string() + " --out " + (dir / "junk").string(), "line 1 has no ID#DATA"},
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

namespace boogie::test {
namespace {

// A commanded walk logs the host's command (BOOGIE_HOST, 100 Hz and at each change) with the
// firmware's mode and ramped command; `boogie log` tabulates it and `boogie plot` draws it
// against what the robot did.
TEST(Telemetry, ACommandedWalkLogsTheHostsCommandAndPlotsIt) {
  const auto dir = fresh_dir("telemetry-host");
  const auto script = dir / "script.csv";
  std::filesystem::create_directories(dir);
  std::ofstream(script) << "t_s,vx_mps,wz_radps,mode\n0,0.1,0,walk\n1,0.25,0.3,walk\n2,0,0,stand\n";
  const CliResult walk = run_boogie("walk --policy none --duration 3 --commands " + script.string() + " --no-plots --out " + (dir / "run").string());
  ASSERT_EQ(walk.exit_code, 0) << walk.err;
  const std::filesystem::path log = dir / "run" / "telemetry.lcmlog";
  const std::map<std::string, int> n = count_log(log);
  // Every 10 ms of the 3,000 traced ticks, and a message more at each of the two changes that
  // fall between.
  ASSERT_EQ(n.count(telemetry::kHostChannel), 1U);
  EXPECT_GE(n.at(telemetry::kHostChannel), 300);
  EXPECT_LE(n.at(telemetry::kHostChannel), 302);
  lcm::LogFile reader(log.string(), "r");
  int walking = 0, standing = 0, ramping = 0;
  for (const lcm::LogEvent* e = reader.readNextEvent(); e != nullptr; e = reader.readNextEvent()) {
    if (e->channel != telemetry::kHostChannel) continue;
    boogie_lcm::host_command_t m;
    ASSERT_GT(m.decode(e->data, 0, e->datalen), 0);
    const double t = static_cast<double>(m.utime) * 1e-6;
    if (t > 0.2 && t < 0.9) {  // the first row, walked
      EXPECT_EQ(m.action, "walk");
      EXPECT_EQ(m.mode, "walk");
      EXPECT_DOUBLE_EQ(m.vx_mps, 0.1);
      EXPECT_NEAR(m.held_vx_mps, 0.1, 1e-9);
      ++walking;
    } else if (t > 1.01 && t < 1.1) {  // the second: the firmware ramps towards it at 1 m/s²
      EXPECT_DOUBLE_EQ(m.vx_mps, 0.25);
      EXPECT_GT(m.held_vx_mps, 0.1);
      EXPECT_LT(m.held_vx_mps, 0.25);
      ++ramping;
    } else if (t > 2.5) {
      EXPECT_EQ(m.action, "stand");
      EXPECT_EQ(m.mode, "stand");
      EXPECT_EQ(m.held_vx_mps, 0.0);
      ++standing;
    }
    EXPECT_EQ(m.seeking, 0);  // no mission
  }
  EXPECT_GE(walking, 60);
  EXPECT_GE(ramping, 5);
  EXPECT_GE(standing, 40);

  const CliResult table = run_boogie("log " + log.string() + " --out " + (dir / "csv").string());
  ASSERT_EQ(table.exit_code, 0) << table.err;
  std::ifstream csv(dir / "csv" / "BOOGIE_HOST.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "utime_us,action,gait,vx_mps,wz_rad_s,mode,held_vx_mps,held_wz_rad_s,seeking,waypoint_x_m,waypoint_y_m");

  const CliResult plot = run_boogie("plot " + (dir / "run").string() + " --out " + (dir / "plots").string());
  ASSERT_EQ(plot.exit_code, 0) << plot.err;
  EXPECT_GT(std::filesystem::file_size(dir / "plots" / "command.png"), 20000U);
  EXPECT_GT(std::filesystem::file_size(dir / "plots" / "power.png"), 20000U);  // the joints' power (issue 22)
  // A walk with no host: the figure is listed as not drawn, with the reason.
  const CliResult plain = run_boogie("walk --policy none --duration 0.5 --no-plots --out " + (dir / "plain").string());
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const CliResult none = run_boogie("plot " + (dir / "plain").string());
  ASSERT_EQ(none.exit_code, 0) << none.err;
  EXPECT_NE(none.out.find("not drawn: command (the log holds no host command"), std::string::npos) << none.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "plain" / "command.png"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace boogie::test
