// `boogie train`, `boogie eval` and `boogie walk --policy` as a user runs them: a short smoke
// training (training runs themselves are benchmarks, not tests), reproducibility, Ctrl-C and
// resume, bad files.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

namespace boogie::test {
namespace {

/// metrics.csv without its wall-clock column (the last).
std::string metrics_without_wall(const std::filesystem::path& csv) {
  std::istringstream in(slurp(csv));
  std::string line, out;
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

int rows(const std::filesystem::path& csv) { return count_lines(slurp(csv)) - 1; }

// Eight episodes with two threads: the first 1000 steps fill the buffer, the last round learns.
constexpr const char* kSmoke = "train --episodes 8 --threads 2 --seed 3";

TEST(TrainCli, ASmokeRunWritesItsFilesAndRepeatsItself) {
  const auto dir = fresh_dir("train");
  const CliResult a = run_boogie(std::string(kSmoke) + " --out " + (dir / "a").string());
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_NE(a.out.find("budget done after 8 episodes"), std::string::npos) << a.out;
  EXPECT_EQ(rows(dir / "a" / "metrics.csv"), 8);
  EXPECT_GT(std::filesystem::file_size(dir / "a" / "training.png"), 10000U);
  ASSERT_EQ(run_boogie(std::string(kSmoke) + " --out " + (dir / "b").string()).exit_code, 0);
  EXPECT_EQ(metrics_without_wall(dir / "a" / "metrics.csv"), metrics_without_wall(dir / "b" / "metrics.csv"));
  EXPECT_EQ(slurp(dir / "a" / "policy.bin"), slurp(dir / "b" / "policy.bin"));

  // The policy it wrote is scored and walked.
  const CliResult e = run_boogie("eval --policy " + (dir / "a" / "policy.bin").string() + " --episodes 2 --json");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  for (const char* key : {"\"reward_mean\"", "\"reward_std\"", "\"falls\"", "\"mean_forward_velocity_mps\"", "\"mean_heading_change_rad\"",
                          "\"worst_duty_factor_error\"", "\"min_stance_3plus_fraction\"", "\"criteria\""}) {
    EXPECT_NE(e.out.find(key), std::string::npos) << key;
  }
  // The firmware runs exported policies only: a trained one is refused with the way to export it.
  const CliResult refused = run_boogie("walk --policy " + (dir / "a" / "policy.bin").string() + " --duration 1 --no-plots --out " + (dir / "w").string());
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_EQ(count_lines(refused.err), 1) << refused.err;
  EXPECT_NE(refused.err.find("boogie export --policy"), std::string::npos) << refused.err;
  const CliResult x = run_boogie("export --policy " + (dir / "a" / "policy.bin").string() + " --calibration-episodes 1 --check-episodes 1 --out " +
                                 (dir / "x").string());
  ASSERT_EQ(x.exit_code, 0) << x.err;
  EXPECT_NE(x.out.find("max |action - float action| over 200 observations"), std::string::npos) << x.out;
  EXPECT_NE(slurp(dir / "x" / "policy.hpp").find("static_assert(kNet.fits() && kNet.accumulators_bounded());"), std::string::npos);
  const std::string bqn = (dir / "x" / "policy.bqn").string();
  const CliResult w = run_boogie("walk --policy " + bqn + " --duration 1 --no-plots --out " + (dir / "w").string());
  ASSERT_EQ(w.exit_code, 0) << w.err;
  EXPECT_NE(slurp(dir / "w" / "summary.json").find("\"sim_time_s\": 1"), std::string::npos);
  const CliResult fe = run_boogie("eval --policy " + bqn + " --episodes 2 --json");
  ASSERT_EQ(fe.exit_code, 0) << fe.err;
  EXPECT_NE(fe.out.find("\"reward_mean\""), std::string::npos) << fe.out;
  std::filesystem::remove_all(dir);
}

// Stopped after six episodes and resumed to eight, a run is the run that went straight to eight.
TEST(TrainCli, ResumeContinuesTheSameRun) {
  const auto dir = fresh_dir("resume");
  ASSERT_EQ(run_boogie(std::string(kSmoke) + " --out " + (dir / "straight").string()).exit_code, 0);
  // Six episodes: the buffer has passed its warm-up, and the updates owed for the last round
  // are pending in the checkpoint.
  ASSERT_EQ(run_boogie("train --episodes 6 --threads 2 --seed 3 --out " + (dir / "split").string()).exit_code, 0);
  const CliResult r = run_boogie("train --resume " + (dir / "split").string() + " --episodes 8");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(metrics_without_wall(dir / "straight" / "metrics.csv"), metrics_without_wall(dir / "split" / "metrics.csv"));
  // The provenance line names the first run's budget; the networks must agree.
  const CliResult a = run_boogie("eval --policy " + (dir / "straight" / "policy.bin").string() + " --episodes 1 --json");
  const CliResult b = run_boogie("eval --policy " + (dir / "split" / "policy.bin").string() + " --episodes 1 --json");
  EXPECT_EQ(a.out.substr(a.out.find("\"episodes\"")), b.out.substr(b.out.find("\"episodes\"")));
  std::filesystem::remove_all(dir);
}

// Ctrl-C: the run ends after its current round with a checkpoint that --resume takes.
// The training world (issue 22): a run on rough ground with the sim-to-real ranges keeps both in
// its checkpoint, its resume runs in the same world, and a resume cannot change it.
TEST(TrainCli, AResumedRunKeepsItsTerrainAndItsSimToRealRanges) {
  const auto dir = fresh_dir("trainworld");
  const CliResult first = run_boogie("train --episodes 2 --threads 2 --terrain rough:0.01 --sim2real --rand-latency-ms 5 --out " + (dir / "run").string());
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const std::string world = "terrain rough:0.01, sim-to-real servo=xm540,deadband_Nm=0.05,latency_s=0.005,strength=0.15,payload=0.5";
  EXPECT_NE(first.err.find(world), std::string::npos) << first.err;
  const CliResult resumed = run_boogie("train --resume " + (dir / "run").string() + " --episodes 3");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find(world), std::string::npos) << resumed.err;
  for (const auto& [args, names] : {std::pair<std::string, std::string>{"train --resume " + (dir / "run").string() + " --terrain flat", "keeps the world it began with"},
                                    {"train --rand-friction 1.2,0.4 --out " + (dir / "x").string(), "--rand-friction '1.2,0.4': expected LO,HI"},
                                    {"train --rand-latency-ms 80 --out " + (dir / "x").string(), "--rand-latency-ms must be in [0, 50]"}}) {
    const CliResult r = run_boogie(args);
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_EQ(count_lines(r.err), 1) << args << ": " << r.err;
    EXPECT_NE(r.err.find(names), std::string::npos) << args << ": " << r.err;
  }
  std::filesystem::remove_all(dir);
}

// Training in MuJoCo (issue 23): the same CLI and outputs, the same run from the same seed, the
// engine kept by the checkpoint, and a resume with --physics ode fine-tunes the run in ODE.
TEST(TrainCli, TrainsInMujocoRepeatsItselfAndFineTunesInOde) {
  const auto dir = fresh_dir("trainmujoco");
  const std::string smoke = std::string(kSmoke) + " --physics mujoco --out ";
  const CliResult a = run_boogie(smoke + (dir / "a").string());
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_NE(a.err.find("physics mujoco, terrain flat"), std::string::npos) << a.err;
  ASSERT_EQ(run_boogie(smoke + (dir / "b").string()).exit_code, 0);
  EXPECT_EQ(rows(dir / "a" / "metrics.csv"), 8);
  EXPECT_EQ(metrics_without_wall(dir / "a" / "metrics.csv"), metrics_without_wall(dir / "b" / "metrics.csv"));
  EXPECT_EQ(slurp(dir / "a" / "policy.bin"), slurp(dir / "b" / "policy.bin"));
  // Not ODE's run: the same seed in the other engine learns from other episodes.
  ASSERT_EQ(run_boogie(std::string(kSmoke) + " --out " + (dir / "ode").string()).exit_code, 0);
  EXPECT_NE(metrics_without_wall(dir / "a" / "metrics.csv"), metrics_without_wall(dir / "ode" / "metrics.csv"));
  // A resume keeps MuJoCo; one with --physics ode goes on in ODE.
  const CliResult kept = run_boogie("train --resume " + (dir / "a").string() + " --episodes 10");
  ASSERT_EQ(kept.exit_code, 0) << kept.err;
  EXPECT_NE(kept.err.find("physics mujoco"), std::string::npos) << kept.err;
  const CliResult tuned = run_boogie("train --resume " + (dir / "a").string() + " --episodes 12 --physics ode");
  ASSERT_EQ(tuned.exit_code, 0) << tuned.err;
  EXPECT_NE(tuned.err.find("physics ode"), std::string::npos) << tuned.err;
  EXPECT_EQ(rows(dir / "a" / "metrics.csv"), 12);
  const CliResult after = run_boogie("train --resume " + (dir / "a").string() + " --episodes 12");
  EXPECT_NE(after.err.find("physics ode"), std::string::npos) << after.err;  // the checkpoint keeps the new engine
  std::filesystem::remove_all(dir);
}

// The terrain curriculum (issue 22): each episode's level is in metrics.csv, the level rises as
// the gait covers its commanded way, and a run split by a resume goes through the same levels
// and episodes as one that is not.
TEST(TrainCli, TheCurriculumsLevelRisesIsRecordedAndSurvivesAResume) {
  const auto dir = fresh_dir("traincurriculum");
  ASSERT_EQ(run_boogie("train --episodes 8 --threads 2 --seed 3 --curriculum --out " + (dir / "straight").string()).exit_code, 0);
  ASSERT_EQ(run_boogie("train --episodes 6 --threads 2 --seed 3 --curriculum --out " + (dir / "split").string()).exit_code, 0);
  const CliResult resumed = run_boogie("train --resume " + (dir / "split").string() + " --episodes 8");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("terrain curriculum"), std::string::npos) << resumed.err;
  const std::string straight = slurp(dir / "straight" / "metrics.csv");
  const std::string split = slurp(dir / "split" / "metrics.csv");
  ASSERT_EQ(straight.substr(0, straight.find('\n')), "episode,steps,reward,thesis_reward,mean_reward_100,eval_reward,terrain_level,wall_s");
  // Every column but the wall time (the last), episode by episode.
  const auto without_wall = [](const std::string& csv) {
    std::string out;
    std::istringstream in(csv);
    for (std::string line; std::getline(in, line);) out += line.substr(0, line.rfind(',')) + "\n";
    return out;
  };
  EXPECT_EQ(without_wall(split), without_wall(straight));
  std::vector<int> levels;
  std::istringstream in(straight);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    const std::size_t wall = line.rfind(',');
    const std::size_t level = line.rfind(',', wall - 1);
    levels.push_back(std::stoi(line.substr(level + 1, wall - level - 1)));
  }
  ASSERT_EQ(levels.size(), 8U);
  EXPECT_EQ(levels[0], 0);  // it starts on flat ground
  for (std::size_t k = 2; k < levels.size(); ++k) EXPECT_LE(std::abs(levels[k] - levels[k - 2]), 2);  // one a episode, a round of two
  EXPECT_GT(levels.back(), 0);  // measured: 0, 0, 2, 2, 4, 4, 6, 6 (the tuned gait walks its commands)
  std::filesystem::remove_all(dir);
}

TEST(TrainCli, CtrlCLeavesACheckpointThatResumes) {
  const auto dir = fresh_dir("ctrlc");
  const auto err = dir / "train.err";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string cmd = std::string("exec ") + BOOGIE_EXE + " train --episodes 1000 --threads 2 --out " + (dir / "run").string() + " 2>" + err.string() + " >/dev/null";
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Its first line says the interrupt handler is in place.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (slurp(err).find("training:") == std::string::npos && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const int done = rows(dir / "run" / "metrics.csv");
  EXPECT_GE(done, 1);
  EXPECT_LT(done, 1000);
  const CliResult r = run_boogie("train --resume " + (dir / "run").string() + " --episodes " + std::to_string(done + 2));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(rows(dir / "run" / "metrics.csv"), done + 2);
  std::filesystem::remove_all(dir);
}

TEST(TrainCli, BadFilesGetOneLineAndNothingIsOverwritten) {
  const auto dir = fresh_dir("trainbad");
  ASSERT_EQ(run_boogie("train --episodes 2 --threads 2 --out " + (dir / "run").string()).exit_code, 0);
  const std::string checkpoint = slurp(dir / "run" / "checkpoint.bin");
  // A second run into the same directory is refused; the first is intact.
  CliResult r = run_boogie("train --episodes 2 --out " + (dir / "run").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("already holds a training run"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(dir / "run" / "checkpoint.bin"), checkpoint);
  // Corrupt files.
  std::string bad = checkpoint;
  bad[bad.size() / 2] = static_cast<char>(bad[bad.size() / 2] ^ 1);
  std::filesystem::create_directories(dir / "corrupt");
  { std::ofstream(dir / "corrupt" / "checkpoint.bin", std::ios::binary) << bad; }
  { std::ofstream(dir / "garbage.bin", std::ios::binary) << "definitely not a policy"; }
  for (const auto& [args, names] : {
           std::pair<std::string, std::string>{"train --resume " + (dir / "corrupt").string(), "is corrupt (CRC-32 mismatch)"},
           {"train --resume " + (dir / "nowhere").string(), "cannot be read"},
           {"eval --policy " + (dir / "garbage.bin").string(), "wrong magic number"},
           {"eval --policy " + (dir / "run" / "checkpoint.bin").string(), "wrong magic number"},
           {"train --algo ppo --out " + (dir / "x").string(), "unknown --algo 'ppo'"},
           {"train --physics bullet --out " + (dir / "x").string(), "unknown --physics 'bullet' (ode or mujoco)"},
           {"train --resume " + (dir / "run").string() + " --physics bullet", "unknown --physics 'bullet' (ode or mujoco)"},
           {"eval --policy " + std::string(BOOGIE_DEFAULT_POLICY) + " --physics bullet", "unknown --physics 'bullet' (ode or mujoco)"},
           {"train --preset fast --out " + (dir / "x").string(), "unknown preset 'fast'"},
           {"eval --policy " + std::string(BOOGIE_DEFAULT_POLICY) + " --command 0.9,0", "--command '0.9,0': vx 0.9 m/s is outside"},
           {"eval --policy " + std::string(BOOGIE_DEFAULT_POLICY) + " --command 0,0 --duration -1", "--duration must be in (0, 3600] s"},
           {"eval --policy " + std::string(BOOGIE_DEFAULT_POLICY) + " --terrain rough:-1", "terrain 'rough:-1': the height must be in (0, 0.1]"},
           {"eval --policy " + std::string(BOOGIE_DEFAULT_POLICY) + " --terrain slope:95", "terrain 'slope:95': the angle must be within +-30"},
           {"eval --policy " + std::string(BOOGIE_DEFAULT_POLICY) + " --terrain steps:abc", "terrain 'steps:abc': steps needs its height"},
       }) {
    r = run_boogie(args);
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_EQ(count_lines(r.err), 1) << args << ": " << r.err;
    EXPECT_NE(r.err.find(names), std::string::npos) << args << ": " << r.err;
  }
  EXPECT_EQ(slurp(dir / "corrupt" / "checkpoint.bin"), bad);  // a failed resume writes nothing
  EXPECT_EQ(slurp(dir / "run" / "checkpoint.bin"), checkpoint);
  // walk --policy with a bad file: nothing written.
  std::filesystem::create_directories(dir / "walk");
  expect_rejected("walk --policy " + (dir / "garbage.bin").string() + " --out DIR", "DIR", dir / "walk", dir / "walk", dir / "walk" / "summary.json",
                  "not an exported policy");
  // A corrupt exported policy: the CRC names it.
  std::string blob = slurp(BOOGIE_DEFAULT_POLICY);
  blob[blob.size() / 3] = static_cast<char>(blob[blob.size() / 3] ^ 4);
  { std::ofstream(dir / "corrupt.bqn", std::ios::binary) << blob; }
  expect_rejected("walk --policy " + (dir / "corrupt.bqn").string() + " --out DIR", "DIR", dir / "walk", dir / "walk", dir / "walk" / "summary.json",
                  "CRC-32 mismatch");
  r = run_boogie("eval --policy " + (dir / "corrupt.bqn").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("corrupt.bqn: CRC-32 mismatch"), std::string::npos) << r.err;
  std::filesystem::remove_all(dir);
}


double json_number(const std::string& json, const std::string& key) {
  const std::size_t at = json.find("\"" + key + "\": ");
  return at == std::string::npos ? std::nan("") : std::stod(json.substr(at + key.size() + 4));
}

// The policy the repository ships, over 20 episodes on seeds it never trained on (training used
// seeds derived from 3), flat ground, earth gravity, commanded straight at 0.3 m/s: every
// acceptance point of the regular gait and eq. 4.1's score, as the firmware runs it (exported,
// int16, 20 Hz inside the 1 kHz tick) and as trained (the float network in the training
// environment), and the two within 0.1 % of each other.
TEST(ShippedPolicy, WalksARegularTripodOnUnseenSeeds) {
  const CliResult r = run_boogie(std::string("eval --policy ") + BOOGIE_DEFAULT_POLICY + " --episodes 20 --seed 5000 --command 0.3,0 --json");
  const CliResult f = run_boogie(std::string("eval --policy ") + BOOGIE_SHIPPED_FLOAT_POLICY + " --episodes 20 --seed 5000 --command 0.3,0 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(f.exit_code, 0) << f.err;
  for (const char* criterion : {"\"no_falls\": true", "\"reward_above_70_84\": true", "\"touchdowns_per_cycle_0_9_to_1_1\": true", "\"duty_0_5_within_0_1\": true",
                                "\"three_feet_95_percent\": true", "\"drift_under_10_percent\": true"}) {
    EXPECT_NE(r.out.find(criterion), std::string::npos) << criterion << " in " << r.out;
    EXPECT_NE(f.out.find(criterion), std::string::npos) << criterion << " in " << f.out;
  }
  const double fixed_point = json_number(r.out, "reward_mean");
  const double floating = json_number(f.out, "reward_mean");
  // The criteria are the thesis' pass marks (issue 21 asks ≥ 110 of eq. 4.1); the policy does
  // better, and these hold it to what policies/README.md says it does (119.65, duty error 0.049,
  // 99.5 % on three feet, drift 0.3 %).
  EXPECT_GE(fixed_point, 117.0);
  EXPECT_LE(json_number(r.out, "worst_duty_factor_error"), 0.055);
  EXPECT_GE(json_number(r.out, "min_stance_3plus_fraction"), 0.99);
  EXPECT_LE(json_number(r.out, "worst_lateral_drift_ratio"), 0.01);
  EXPECT_LE(json_number(r.out, "worst_vx_rms_error_mps"), 0.03);
  // Measured: 119.651 against 119.655, −0.003 %; the bound is 0.1 % (a fault in the quantisation
  // or the 9-tick action delay moves the reward by percents).
  EXPECT_LE(std::abs(fixed_point - floating), 0.001 * std::abs(floating)) << fixed_point << " vs " << floating;
  std::printf("[figure] shipped policy, 20 unseen seeds, in the firmware (int16): %s", r.out.c_str());
  std::printf("[figure] the same, float network in the training environment: %s", f.out.c_str());
  std::printf("[figure] reward int16 %.3f vs float %.3f: %+.2f %%\n", fixed_point, floating, 100.0 * (fixed_point - floating) / floating);
  // `boogie walk` takes it by default for the tripod.
  const auto dir = fresh_dir("shipped");
  const CliResult w = run_boogie("walk --duration 1 --no-plots --out " + dir.string());
  ASSERT_EQ(w.exit_code, 0) << w.err;
  EXPECT_NE(w.out.find("policy " + std::string(BOOGIE_DEFAULT_POLICY)), std::string::npos) << w.out;
  const CliResult fixed = run_boogie("walk --duration 1 --policy none --no-plots --out " + dir.string());
  EXPECT_NE(fixed.out.find("fixed mu and lags"), std::string::npos) << fixed.out;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace boogie::test

namespace boogie::test {
namespace {

// `boogie eval --command`: a host holds the command in every episode, over the wire, and the
// report gives its tracking (per-cycle RMS error after 1 s) and how far the CG strayed.
TEST(TrainCli, EvalHoldsACommandAndReportsItsTracking) {
  const CliResult r = run_boogie(std::string("eval --policy ") + BOOGIE_DEFAULT_POLICY + " --episodes 2 --duration 5 --command 0.2,0 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json report = nlohmann::json::parse(r.out);
  ASSERT_EQ(report["command_tracking"]["command"], "0.2,0") << r.out;
  const double vx_error = json_number(r.out, "vx_rms_error_mps");
  const double worst = json_number(r.out, "worst_vx_rms_error_mps");
  const double v = json_number(r.out, "mean_forward_velocity_mps");
  const double farthest = json_number(r.out, "max_distance_from_start_m");
  std::printf("[figure] eval --command 0.2,0 (the shipped policy, 2 episodes of 5 s): %.3f m/s, RMS error %.4f m/s\n", v, vx_error);
  // The shipped policy observes the command and tracks it (the acceptance over 20 seeds is
  // ShippedPolicy.TracksEveryCommandOnUnseenSeeds'): a small error, not none.
  EXPECT_GT(vx_error, 0.0);
  EXPECT_LT(vx_error, 0.03);
  EXPECT_GE(worst, vx_error);
  EXPECT_GT(farthest, 0.5);  // it walked
  EXPECT_LT(farthest, 0.35 * 5.0);
  // Energy (issue 22): measured 1.57 for the bare CPG at 0.2 m/s (Energy.*); a small legged robot: about 1 to 3.
  const double cot = json_number(r.out, "cost_of_transport");
  EXPECT_GT(cot, 1.0);
  EXPECT_LT(cot, 2.5);
  EXPECT_GT(json_number(r.out, "mean_mechanical_power_W"), 1.0);
  const CliResult none = run_boogie(std::string("eval --policy ") + BOOGIE_DEFAULT_POLICY + " --episodes 1 --duration 2 --json");
  ASSERT_EQ(none.exit_code, 0) << none.err;
  EXPECT_TRUE(nlohmann::json::parse(none.out)["command_tracking"].is_null()) << none.out;
}

// `boogie eval` in another world, and of a constant action (the fixed settings' sweep): the
// share of steps at each bound is the action's own, successes need no fall and half the way the
// command would have taken the robot, and the report names the world.
TEST(TrainCli, EvalScoresAConstantActionInAWorldItNames) {
  const CliResult c = run_boogie("eval --action=0,-0.5,-1 --episodes 2 --duration 3 --command 0.3,0 --payload 0.5 --json");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  const nlohmann::json j = nlohmann::json::parse(c.out);
  EXPECT_TRUE(j["policy"].is_null());
  EXPECT_EQ(j["action_at_bounds"], nlohmann::json({0.0, 0.0, 1.0})) << c.out;
  EXPECT_EQ(j["world"], "flat, payload 50 %");
  EXPECT_EQ(j["successes"], 2) << c.out;  // measured: 0.31 m/s under +50 %, no fall
  EXPECT_GT(j["mean_progress"].get<double>(), 0.8);
  EXPECT_LT(j["mean_progress"].get<double>(), 1.2);
  // Slipping on ice under a moving command is no success, though nothing fell.
  const CliResult still = run_boogie("eval --action=0,-1,-1 --episodes 1 --duration 3 --command 0.3,0 --friction 0.1 --json");
  ASSERT_EQ(still.exit_code, 0) << still.err;
  const nlohmann::json s = nlohmann::json::parse(still.out);
  std::printf("[figure] eval on ice (friction 0.1): progress %.3f, falls %d, successes %d\n", s["mean_progress"].get<double>(),
              s["falls"].get<int>(), s["successes"].get<int>());
  EXPECT_EQ(s["successes"], 0) << still.out;
  for (const auto& [args, names] : {std::pair<std::string, std::string>{"eval --action 0,0", "--action '0,0': expected 3 numbers, got 2"},
                                    {"eval --action 0,0,2", "--action '0,0,2': expected 3 numbers in [-1, 1]"},
                                    {"eval", "give --policy or --action"},
                                    {"eval --action 0,0,0 --servo xm540:9", "--servo 'xm540:9': the voltage must be a number in [11.1, 14.8]"}}) {
    const CliResult r = run_boogie(args);
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_EQ(count_lines(r.err), 1) << args << ": " << r.err;
    EXPECT_NE(r.err.find(names), std::string::npos) << args << ": " << r.err;
  }
}

// `boogie export` of the shipped trained policy gives the shipped blob and header byte for byte,
// and its int16 actions stay within 1e-2 of the float network's over 10,000 observations of
// rollouts (50 episodes on seeds neither training nor calibration used).
// Sim-to-sim (issue 23): `policy`, trained in `own`, scored in both engines on the same 20 unseen
// seeds at 0.3 m/s (`eval --physics both`): no fall in either, eq. 4.1 in `other` within 15 % of
// its own engine's; on rough 1 cm in `other` no fall.
void expect_walks_in_the_other_engine(const std::string& policy, const std::string& own, const std::string& other) {
  const CliResult r = run_boogie("eval --policy " + policy + " --episodes 20 --seed 5000 --command 0.3,0 --physics both --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json both = nlohmann::json::parse(r.out);
  ASSERT_EQ(both["ode"]["physics"], "ode");
  ASSERT_EQ(both["mujoco"]["physics"], "mujoco");
  EXPECT_EQ(both["mujoco"]["falls"], 0);
  EXPECT_EQ(both["ode"]["falls"], 0);
  const double mujoco_over_ode = both["sim_to_sim"]["reward_mujoco_over_ode"].get<double>();
  EXPECT_NEAR(mujoco_over_ode, both["mujoco"]["reward_mean"].get<double>() / both["ode"]["reward_mean"].get<double>(), 1e-12);
  const double other_over_own = both[other]["reward_mean"].get<double>() / both[own]["reward_mean"].get<double>();
  EXPECT_NEAR(other_over_own, 1.0, 0.15);
  const CliResult rough = run_boogie("eval --policy " + policy + " --episodes 20 --seed 5000 --command 0.3,0 --physics " + other +
                                     " --terrain rough:0.01 --json");
  ASSERT_EQ(rough.exit_code, 0) << rough.err;
  const nlohmann::json on_rough = nlohmann::json::parse(rough.out);
  EXPECT_EQ(on_rough["physics"], other);
  EXPECT_EQ(on_rough["falls"], 0);
  std::printf("[figure] trained in %s, 20 unseen seeds, flat: reward %s %.2f, %s %.2f (%.3f); falls ODE %d, MuJoCo %d; rough 1 cm in %s: "
              "reward %.2f, falls %d, %.0f %% of the way\n",
              own.c_str(), own.c_str(), both[own]["reward_mean"].get<double>(), other.c_str(), both[other]["reward_mean"].get<double>(),
              other_over_own, both["ode"]["falls"].get<int>(), both["mujoco"]["falls"].get<int>(), other.c_str(),
              on_rough["reward_mean"].get<double>(), on_rough["falls"].get<int>(), 100.0 * on_rough["mean_progress"].get<double>());
}

// The shipped policy, trained in ODE, in MuJoCo.
TEST(ShippedPolicy, WalksInTheEngineItWasNotTrainedIn) { expect_walks_in_the_other_engine(BOOGIE_DEFAULT_POLICY, "ode", "mujoco"); }

// The other way round: the policy trained in MuJoCo (policies/README.md), in ODE.
TEST(ShippedPolicy, ThePolicyTrainedInMujocoWalksInOde) { expect_walks_in_the_other_engine(BOOGIE_MUJOCO_POLICY, "mujoco", "ode"); }

TEST(ShippedPolicy, ExportReproducesTheShippedFilesAndStaysWithin1e2) {
  const auto dir = fresh_dir("export");
  const CliResult x = run_boogie(std::string("export --policy ") + BOOGIE_SHIPPED_FLOAT_POLICY + " --check-episodes 50 --out " + dir.string());
  ASSERT_EQ(x.exit_code, 0) << x.err;
  EXPECT_EQ(slurp(dir / "policy.bqn"), slurp(BOOGIE_DEFAULT_POLICY));
  EXPECT_EQ(slurp(dir / "policy.hpp"), slurp(BOOGIE_SHIPPED_POLICY_HEADER));
  const std::string key = "over 10000 observations of rollouts: int16 (the firmware's inference) ";
  const std::size_t at = x.out.find(key);
  ASSERT_NE(at, std::string::npos) << x.out;
  const double err = std::stod(x.out.substr(at + key.size()));
  // The budget is 1e-2 (docs/ARCHITECTURE.md, "Learning"); measured 9.44e-3 (the second lag's
  // output, once: the others within 2.3e-4), and the export is the same bytes every time.
  EXPECT_LE(err, 1e-2);
  std::printf("[figure] %s", x.out.c_str());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace boogie::test

namespace boogie::test {
namespace {

/// One held command of issue 21's acceptance.
struct CommandCase {
  const char* gravity;
  double vx_mps, wz_rad_s, duration_s;
  double vx_bound_mps;   ///< the worst episode's RMS error of vx (NaN: not judged)
  double wz_bound_rad_s;  ///< ... of ωz
  double stray_bound_m;   ///< the farthest the CG may stray from its start (NaN: not judged)
};

// The shipped, command-conditioned policy in the firmware (int16, over the wire), each command
// held over 20 seeds that training never used (5000..5019), flat ground: the tracking bounds of
// issue 21 on earth, and 0 falls on mars and the moon under the same commands scaled by Froude
// (speeds × √(g/g_earth), as the firmware's own motion limits scale).
TEST(ShippedPolicy, TracksEveryCommandOnUnseenSeeds) {
  const double nan = std::nan("");
  std::vector<CommandCase> cases = {
      {"earth", 0.1, 0.0, 10, 0.03, nan, nan},   {"earth", 0.2, 0.0, 10, 0.03, nan, nan},   {"earth", 0.3, 0.0, 10, 0.03, nan, nan},
      {"earth", -0.1, 0.0, 10, nan, nan, nan},   {"earth", 0.15, 0.3, 10, nan, 0.05, nan},  {"earth", 0.15, -0.3, 10, nan, 0.05, nan},
      {"earth", 0.15, 0.6, 10, nan, 0.05, nan},  {"earth", 0.15, -0.6, 10, nan, 0.05, nan}, {"earth", 0.0, 0.5, 14, nan, nan, 0.1},
      {"earth", 0.0, -0.5, 14, nan, nan, 0.1},
  };
  for (const auto& [gravity, g] : {std::pair<const char*, double>{"mars", 3.72076}, {"moon", 1.62}}) {
    const double s = std::sqrt(g / 9.80665);
    for (const auto& [vx, wz, d] : {std::array<double, 3>{0.3, 0.0, 10}, {-0.1, 0.0, 10}, {0.15, 0.6, 10}, {0.15, -0.6, 10}, {0.0, 0.5, 14}}) {
      // Printed to 4 decimals below: truncated, so that the command stays within the scaled bounds.
      cases.push_back({gravity, std::trunc(vx * s * 1e4) / 1e4, std::trunc(wz * s * 1e4) / 1e4, d, nan, nan, nan});
    }
  }
  for (const CommandCase& c : cases) {
    char command[64];
    std::snprintf(command, sizeof command, "%.4f,%.4f", c.vx_mps, c.wz_rad_s);
    const std::string label = std::string(c.gravity) + " " + command;
    const CliResult r = run_boogie(std::string("eval --policy ") + BOOGIE_DEFAULT_POLICY + " --episodes 20 --seed 5000 --gravity " + c.gravity +
                                   " --command=" + command + " --duration " + std::to_string(c.duration_s) + " --json");
    ASSERT_EQ(r.exit_code, 0) << label << ": " << r.err;
    EXPECT_EQ(json_number(r.out, "falls"), 0.0) << label;
    const double vx_worst = json_number(r.out, "worst_vx_rms_error_mps");
    const double wz_worst = json_number(r.out, "worst_wz_rms_error_radps");
    const double stray = json_number(r.out, "max_distance_from_start_m");
    if (!std::isnan(c.vx_bound_mps)) {
      EXPECT_LE(vx_worst, c.vx_bound_mps) << label;
    }
    if (!std::isnan(c.wz_bound_rad_s)) {
      EXPECT_LE(wz_worst, c.wz_bound_rad_s) << label;
    }
    if (!std::isnan(c.stray_bound_m)) {
      EXPECT_LE(stray, c.stray_bound_m) << label;
    }
    std::printf("[figure] shipped policy, %s, 20 unseen seeds: falls %g, vx %.4f (RMS %.4f, worst %.4f), wz %.4f (RMS %.4f, worst %.4f), "
                "strayed at most %.3f m\n",
                label.c_str(), json_number(r.out, "falls"), json_number(r.out, "vx_mean_mps"), json_number(r.out, "vx_rms_error_mps"), vx_worst,
                json_number(r.out, "wz_mean_radps"), json_number(r.out, "wz_rms_error_radps"), wz_worst, stray);
  }
}

}  // namespace
}  // namespace boogie::test
