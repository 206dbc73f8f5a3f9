#include "train_command.hpp"

#include <unistd.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <mutex>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "boogie/io/atomic_file.hpp"
#include "boogie/train/mpi_rollouts.hpp"
#include "boogie/train/trainer.hpp"
#include "plot_command.hpp"
#include "options.hpp"
#include "policy_run.hpp"
#include "stop_signal.hpp"

namespace boogie::cli {

namespace {

struct TrainOptions {
  std::string algo;  ///< empty: ddpg for the thesis preset, td3 for the default
  std::string preset = "default";
  std::string out = "out/train";
  int episodes = 0;  ///< 0: the preset's budget
  int threads = 2;
  std::uint64_t seed = 1;
  std::string resume;
  bool threads_given = false;
  double late_after_s = 0.0;    ///< under mpirun; 0: three times the median episode time so far
  std::string worker_fault;     ///< under mpirun, for testing: "RANK:exit@N" or "RANK:delay=S[@N]"
};

train::Algo parse_algo(const std::string& s) {
  if (s == "ddpg") return train::Algo::kDdpg;
  if (s == "td3") return train::Algo::kTd3;
  throw std::runtime_error("unknown --algo '" + s + "' (ddpg or td3)");
}

std::string fmt_time(double s) {
  char b[32];
  const long t = std::lround(std::max(0.0, s));
  std::snprintf(b, sizeof b, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return b;
}

/// The run on this process: its episodes in `o.threads` threads, or on `workers`.
void train_here(const TrainOptions& o, train::MpiRollouts* workers) {
  if (o.threads < 1 || o.threads > 64) throw std::runtime_error("--threads must be in 1..64, got " + std::to_string(o.threads));
  if (o.episodes < 0 || o.episodes > 1'000'000) throw std::runtime_error("--episodes must be in 1..1000000");
  const int threads = workers != nullptr ? workers->width() : o.threads;
  std::unique_ptr<train::Trainer> trainer;
  std::filesystem::path dir;
  if (!o.resume.empty()) {
    dir = o.resume;
    trainer = train::Trainer::resume(dir, o.episodes);
  } else {
    dir = o.out;
    if (std::filesystem::exists(dir / "checkpoint.bin")) {
      throw std::runtime_error("'" + dir.string() + "' already holds a training run (checkpoint.bin): --resume " + dir.string() + " continues it, or choose another --out");
    }
    const std::string algo_name = o.algo.empty() ? (o.preset == "thesis" ? "ddpg" : "td3") : o.algo;
    const train::Algo algo = parse_algo(algo_name);
    const train::TrainPreset preset = train::train_preset(o.preset, algo);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw std::runtime_error("cannot create --out '" + dir.string() + "': " + ec.message());
    trainer = std::make_unique<train::Trainer>(preset, algo, threads, o.seed, o.episodes > 0 ? o.episodes : preset.max_episodes);
    trainer->set_provenance("boogie train --preset " + o.preset + " --algo " + algo_name + " --seed " + std::to_string(o.seed) +
                            " --threads " + std::to_string(threads) + " --episodes " + std::to_string(trainer->max_episodes()) +
                            (workers != nullptr ? " (under mpirun, " + std::to_string(threads) + " worker ranks)" : ""));
  }
  if (workers != nullptr) {
    workers->use_preset(trainer->preset());
    trainer->use_rollouts(*workers);
  }
  const std::atomic<bool>& stop = catch_stop_signals();
  const bool tty = ::isatty(::fileno(stderr)) != 0;
  const int total = trainer->max_episodes();
  const int first = trainer->episodes_done();
  std::fprintf(stderr, "training: preset %s, %s, %d episodes of %d steps, %s\n", trainer->preset().name.c_str(),
               trainer->algo() == train::Algo::kTd3 ? "TD3" : "DDPG", total, trainer->preset().env.steps, first > 0 ? ("resuming after episode " + std::to_string(first)).c_str() : "from scratch");
  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t steps_at_start = trainer->env_steps();
  std::optional<double> last_eval;
  const auto on_episode = [&](const train::EpisodeRecord& e) {
    if (e.eval_reward) last_eval = e.eval_reward;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double per_episode = elapsed / std::max(1, e.episode - first);
    const double steps_per_s = static_cast<double>(trainer->env_steps() - steps_at_start) / std::max(1e-9, elapsed);
    char eval[32] = "-";
    if (last_eval) std::snprintf(eval, sizeof eval, "%.1f", *last_eval);
    if (tty) {
      const int width = 24;
      const int filled = static_cast<int>(width * e.episode / std::max(1, total));
      std::fprintf(stderr, "\r  episode %d/%d [%s%s] %5.0f steps/s  mean100 %7.2f  eval %s  ETA %s   ", e.episode, total,
                   std::string(static_cast<std::size_t>(filled), '=').c_str(), std::string(static_cast<std::size_t>(width - filled), ' ').c_str(),
                   steps_per_s, e.mean_reward_100, eval, fmt_time(per_episode * (total - e.episode)).c_str());
    } else if (e.episode % 10 == 0 || e.episode == total) {
      std::fprintf(stderr, "  episode %d/%d  %.0f steps/s  reward %.2f  mean100 %.2f  eval %s  ETA %s\n", e.episode, total, steps_per_s, e.reward,
                   e.mean_reward_100, eval, fmt_time(per_episode * (total - e.episode)).c_str());
    }
  };
  const train::Trainer::End end = trainer->run(dir, stop, on_episode);
  if (tty) std::fprintf(stderr, "\n");
  if (workers != nullptr) workers->stop();
  {  // the run's policy walking one noise-free episode (what `boogie plot` and `boogie view` show), and the training curve
    telemetry::LcmLogWriter log(dir / "telemetry.lcmlog");
    record_policy_episode(trainer->policy(), o.seed, log);
    log.commit();
    draw_run(dir / "telemetry.lcmlog", dir / "metrics.csv", dir,
             "preset " + trainer->preset().name + ", " + (trainer->algo() == train::Algo::kTd3 ? "TD3" : "DDPG"), {"training"});
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s after %d episodes (%llu environment steps, %.0f steps/s, %s this run)\n",
              end == train::Trainer::End::kInterrupted ? "interrupted"
              : end == train::Trainer::End::kStopRule  ? "stopping rule met"
                                                      : "budget done",
              trainer->episodes_done(), static_cast<unsigned long long>(trainer->env_steps()),
              static_cast<double>(trainer->env_steps() - steps_at_start) / std::max(1e-9, elapsed), fmt_time(elapsed).c_str());
  if (workers != nullptr) {
    std::printf("  episodes by rank:");
    for (const train::WorkerStats& w : workers->stats()) {
      std::printf(" %d: %d (%d late, %d superseded);", w.rank, w.results, w.late, w.superseded);
    }
    std::printf(" 0 (the learner): %d\n", workers->episodes_run_here());
  }
  std::printf("  wrote %s/{policy.bin, checkpoint.bin, metrics.csv, training.{png, svg}, telemetry.lcmlog}%s\n", dir.string().c_str(),
              end == train::Trainer::End::kInterrupted ? ("; --resume " + dir.string() + " continues").c_str() : "");
  if (end == train::Trainer::End::kInterrupted) throw CLI::RuntimeError(128 + stop_signal());
}

/// `boogie train`, alone or as one rank under mpirun: rank 0 learns, the other ranks collect its
/// episodes (mpi_rollouts.hpp).
void run_train(const TrainOptions& o) {
  if (!(o.late_after_s >= 0.0 && o.late_after_s <= 86400.0)) throw std::runtime_error("--late-after must be in 0..86400 s");
  train::WorkerFault fault;
  if (!o.worker_fault.empty()) {
    try {
      fault = train::parse_worker_fault(o.worker_fault);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("--worker-fault: ") + e.what());
    }
  }
  if (!train::launched_by_mpirun()) return train_here(o, nullptr);
  train::MpiSession mpi;
  if (mpi.rank() > 0) return train::run_mpi_worker(mpi, fault);
  if (mpi.size() == 1) return train_here(o, nullptr);
  // The rollouts release the workers on every way out of here. (Under --enable-recovery mpirun
  // exits 0 whatever rank 0 returns, even after MPI_Abort: measured with Open MPI 4.1.4.)
  train::MpiRollouts workers(mpi, o.late_after_s);
  if (o.threads_given) throw std::runtime_error("under mpirun each worker rank collects one episode at a time: leave --threads out (-np N gives N-1)");
  const char* recovery = std::getenv("OMPI_MCA_orte_enable_recovery");
  if (recovery == nullptr || std::string(recovery) != "1") {
    std::fprintf(stderr, "note: without `mpirun --enable-recovery` a worker that dies ends the whole job\n");
  }
  train_here(o, &workers);
}

}  // namespace

void add_train_command(CLI::App& app) {
  auto o = std::make_shared<TrainOptions>();
  CLI::App* cmd = app.add_subcommand(
      "train",
      "Train the policy that sets the CPG's amplitude and lags (thesis ch. 4 and 6) against the\n"
      "simulator: episodes of 200 steps of 0.05 s, in worker threads. Writes DIR/policy.bin (the\n"
      "best noise-free actor, or the last one for the thesis preset), DIR/checkpoint.bin (Ctrl-C\n"
      "keeps it; --resume DIR continues the same run), DIR/metrics.csv, DIR/training.png and .svg (the\n"
      "reward curve) and DIR/telemetry.lcmlog (the policy's noise-free episode; `boogie plot DIR` draws it).\n"
      "The same --seed and --threads give the same run.\n"
      "Across processes or machines: `mpirun --enable-recovery -np N boogie train ...` learns on rank 0\n"
      "and collects the episodes on ranks 1..N-1, one each at a time: the same run as --threads N-1.\n"
      "A late or dead worker does not stop it (its episode goes to another rank, or to rank 0).");
  cmd->add_option("--algo", o->algo, "ddpg or td3; default: ddpg for --preset thesis, td3 for default");
  cmd->add_option("--preset", o->preset, "thesis (every value of tables 6.1-6.4) or default (docs/ARCHITECTURE.md, \"Learning\")")
      ->capture_default_str();
  cmd->add_option("--out", o->out, "output directory DIR (created; refused if it already holds a run)")->capture_default_str();
  cmd->add_option("--episodes", o->episodes, "episode budget; default: the preset's (thesis 2500, default 200)");
  cmd->add_option("--threads", o->threads, "worker threads collecting episodes, 1..64 (not under mpirun: its ranks are the workers)")
      ->capture_default_str()
      ->each([o](const std::string&) { o->threads_given = true; });
  cmd->add_option("--seed", o->seed, "seed of everything random")->capture_default_str();
  cmd->add_option("--resume", o->resume, "continue the run checkpointed in DIR (its preset, algorithm, seed and threads)");
  cmd->add_option("--late-after", o->late_after_s,
                  "under mpirun: seconds after which a worker's episode is also given to another rank; 0: three times the median "
                  "episode time so far (30 s before the first)")
      ->capture_default_str();
  cmd->add_option("--worker-fault", o->worker_fault,
                  "under mpirun, to test the fault tolerance: RANK:exit@N (the rank kills itself at its N-th episode) or "
                  "RANK:delay=S[@N] (it answers S seconds late, from its N-th episode on)");
  cmd->callback([o] { run_train(*o); });
}

namespace {

struct EvalOptions {
  std::string policy;
  int episodes = 20;
  std::uint64_t seed = 1000;
  std::string gravity = "earth";
  std::string terrain = "flat";
  int threads = 2;
  bool json = false;
  std::string command;      ///< VX,WZ held by a host; empty: none (the firmware's start command)
  double duration_s = 0.0;  ///< 0: the preset's episode
};

struct EvalEpisode {
  std::uint64_t seed = 0;
  double reward = 0.0;
  walk::WalkSummary s;
};

double mean_of(const std::vector<EvalEpisode>& v, double (*get)(const EvalEpisode&)) {
  double sum = 0.0;
  for (const EvalEpisode& e : v) sum += get(e);
  return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
}

void run_eval(const EvalOptions& o) {
  if (o.episodes < 1 || o.episodes > 10000) throw std::runtime_error("--episodes must be in 1..10000");
  if (o.threads < 1 || o.threads > 64) throw std::runtime_error("--threads must be in 1..64");
  // A trained policy runs as a float network in the training environment; an exported one in
  // the firmware (its int16 inference, 20 Hz in the 1 kHz tick), in the same environment.
  const bool exported = is_exported_policy(o.policy);
  const std::shared_ptr<const fw::QuantisedPolicy> blob = exported ? load_exported_policy(o.policy) : nullptr;
  train::Policy policy;
  if (exported) {
    policy.preset = "default";
    policy.action_space = blob->mapping.space;
  } else {
    policy = train::load_policy(o.policy);
  }
  const env::EnvConfig preset = train::env_preset(policy.preset);
  walk::WalkSpec world = preset.walk;
  world.plant.gravity_mps2 = parse_gravity_option(o.gravity);
  world.plant.terrain = parse_terrain_option(o.terrain, o.seed);
  world.control = controller_for_gravity(policy.preset, world.control, world.plant.gravity_mps2, o.gravity);
  world.duration_s = o.duration_s > 0.0 ? o.duration_s : preset.steps * preset.sample_s;
  if (!(o.duration_s >= 0.0 && o.duration_s <= 3600.0)) throw std::runtime_error("--duration must be in (0, 3600] s");
  if (!o.command.empty()) {
    const core::MotionConfig& m = world.control.motion;  // the firmware's bounds under this gravity
    auto plan = std::make_shared<host::HostPlan>();
    try {
      plan->script.push_back({0.0, host::parse_command(o.command, {m.vx_min_mps, m.vx_max_mps, m.wz_max_rad_s})});
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(e.what());
    }
    world.host = plan;
  }
  world.policy = blob;
  const env::EnvConfig config = policy_env(policy, world, true);
  std::vector<EvalEpisode> episodes(static_cast<std::size_t>(o.episodes));
  std::atomic<int> next{0};
  std::vector<std::thread> pool;
  std::exception_ptr error;
  std::mutex error_mutex;
  for (int t = 0; t < std::min(o.threads, o.episodes); ++t) {
    pool.emplace_back([&] {
      try {
        env::Env env(config);
        for (int i = next++; i < o.episodes; i = next++) {
          EvalEpisode& e = episodes[static_cast<std::size_t>(i)];
          e.seed = o.seed + static_cast<std::uint64_t>(i);
          const PolicyRun run = exported ? run_firmware_policy(env, e.seed) : run_policy(env, policy, e.seed);
          e.reward = run.thesis_reward;
          e.s = run.result.summary;
        }
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        error = std::current_exception();
      }
    });
  }
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);

  const double reward = mean_of(episodes, [](const EvalEpisode& e) { return e.reward; });
  double var = 0.0;
  for (const EvalEpisode& e : episodes) var += (e.reward - reward) * (e.reward - reward);
  const double std_reward = std::sqrt(var / static_cast<double>(episodes.size()));
  int falls = 0;
  double worst_duty_error = 0.0, min_3plus = 1.0, worst_drift_ratio = 0.0, min_steps = 1e9, max_steps = 0.0;
  std::array<double, robot::kNumLegs> steps_by_leg{};    // touchdowns per cycle, mean over the episodes
  std::array<double, robot::kNumLegs> chatter_by_leg{};  // contact chatter per episode, mean
  for (const EvalEpisode& e : episodes) {
    falls += e.s.fell || e.s.done_reason ? 1 : 0;
    for (double d : e.s.duty_factor) worst_duty_error = std::max(worst_duty_error, std::abs(d - 0.5));
    min_3plus = std::min(min_3plus, e.s.stance_3plus_fraction);
    worst_drift_ratio = std::max(worst_drift_ratio, e.s.distance_m > 0 ? std::abs(e.s.lateral_drift_m) / e.s.distance_m : 1.0);
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      min_steps = std::min(min_steps, e.s.touchdowns_per_cycle[leg]);
      max_steps = std::max(max_steps, e.s.touchdowns_per_cycle[leg]);
      steps_by_leg[leg] += e.s.touchdowns_per_cycle[leg] / static_cast<double>(episodes.size());
      chatter_by_leg[leg] += e.s.contact_chatter[leg] / static_cast<double>(episodes.size());
    }
  }
  const auto per_leg = [](const std::array<double, robot::kNumLegs>& v, const char* sep, const char* format) {
    std::string out;
    char b[32];
    for (std::size_t leg = 0; leg < v.size(); ++leg) {
      std::snprintf(b, sizeof b, format, v[leg]);
      out += (leg ? sep : "") + std::string(b);
    }
    return out;
  };
  // A regular gait: every foot steps once a cycle, no foot skips one or steps twice.
  const bool one_step_per_cycle = min_steps >= 0.9 && max_steps <= 1.1;
  const double v = mean_of(episodes, [](const EvalEpisode& e) { return e.s.mean_forward_velocity_mps; });
  const double heading = mean_of(episodes, [](const EvalEpisode& e) { return e.s.heading_change_rad; });
  const double drift = mean_of(episodes, [](const EvalEpisode& e) { return e.s.lateral_drift_m; });
  const bool tripod = preset.walk.gait == core::Gait::kTripod;
  // Under a command: each episode's tracking of it (whole cycles after 1 s) and how far it strayed.
  double vx_rms = 0.0, wz_rms = 0.0, vx_rms_worst = 0.0, wz_rms_worst = 0.0, farthest = 0.0, vx_mean = 0.0, wz_mean = 0.0;
  for (const EvalEpisode& e : episodes) {
    farthest = std::max(farthest, e.s.max_distance_from_start_m);
    if (e.s.command_tracking.empty() || !e.s.command_tracking.front().vx_rms_error_mps) continue;
    const walk::CommandTracking& t = e.s.command_tracking.front();
    vx_rms += *t.vx_rms_error_mps / static_cast<double>(episodes.size());
    wz_rms += *t.wz_rms_error_rad_s / static_cast<double>(episodes.size());
    vx_rms_worst = std::max(vx_rms_worst, *t.vx_rms_error_mps);
    wz_rms_worst = std::max(wz_rms_worst, *t.wz_rms_error_rad_s);
    vx_mean += t.vx_mean_mps.value_or(0.0) / static_cast<double>(episodes.size());
    wz_mean += t.wz_mean_rad_s.value_or(0.0) / static_cast<double>(episodes.size());
  }
  // Energy: the mean power, and the cost of transport of the episodes that moved.
  const double power = mean_of(episodes, [](const EvalEpisode& e) { return e.s.mean_mechanical_power_W; });
  double cot_sum = 0.0;
  int cot_n = 0;
  for (const EvalEpisode& e : episodes) {
    if (!e.s.cost_of_transport) continue;
    cot_sum += *e.s.cost_of_transport;
    ++cot_n;
  }
  char cot[32] = "null";
  if (cot_n > 0) std::snprintf(cot, sizeof cot, "%.6g", cot_sum / cot_n);
  char tracking[384] = "null";
  if (!o.command.empty()) {
    std::snprintf(tracking, sizeof tracking,
                  "{\"command\": \"%s\", \"vx_mean_mps\": %.6g, \"wz_mean_radps\": %.6g, \"vx_rms_error_mps\": %.6g, \"wz_rms_error_radps\": %.6g, "
                  "\"worst_vx_rms_error_mps\": %.6g, \"worst_wz_rms_error_radps\": %.6g, \"max_distance_from_start_m\": %.6g}",
                  o.command.c_str(), vx_mean, wz_mean, vx_rms, wz_rms, vx_rms_worst, wz_rms_worst, farthest);
  }
  if (o.json) {
    std::printf("{\"policy\": \"%s\", \"preset\": \"%s\", \"gravity\": \"%s\", \"terrain\": \"%s\", \"episodes\": %d, \"first_seed\": %llu, "
                "\"reward_mean\": %.6g, \"reward_std\": %.6g, \"falls\": %d, \"mean_forward_velocity_mps\": %.6g, "
                "\"mean_heading_change_rad\": %.6g, \"mean_lateral_drift_m\": %.6g, \"worst_lateral_drift_ratio\": %.6g, "
                "\"worst_duty_factor_error\": %.6g, \"min_stance_3plus_fraction\": %.6g, \"min_touchdowns_per_cycle\": %.6g, "
                "\"max_touchdowns_per_cycle\": %.6g, \"touchdowns_per_cycle_by_leg\": [%s], \"contact_chatter_by_leg\": [%s], "
                "\"criteria\": {\"no_falls\": %s, \"reward_above_70_84\": %s, \"touchdowns_per_cycle_0_9_to_1_1\": %s, \"duty_0_5_within_0_1\": %s, "
                "\"three_feet_95_percent\": %s, \"drift_under_10_percent\": %s}, \"mean_mechanical_power_W\": %.6g, \"cost_of_transport\": %s, "
                "\"command_tracking\": %s}\n",
                o.policy.c_str(), policy.preset.c_str(), o.gravity.c_str(), o.terrain.c_str(), o.episodes, static_cast<unsigned long long>(o.seed),
                reward, std_reward, falls, v, heading, drift, worst_drift_ratio, worst_duty_error, min_3plus, min_steps, max_steps,
                per_leg(steps_by_leg, ", ", "%.6g").c_str(), per_leg(chatter_by_leg, ", ", "%.6g").c_str(),
                falls == 0 ? "true" : "false", reward > 70.84 ? "true" : "false", one_step_per_cycle ? "true" : "false",
                tripod && worst_duty_error <= 0.1 ? "true" : "false", min_3plus >= 0.95 ? "true" : "false", worst_drift_ratio < 0.1 ? "true" : "false",
                power, cot, tracking);
    return;
  }
  std::printf("policy %s (preset %s), %d episodes from seed %llu, %s gravity, %s terrain\n", o.policy.c_str(), policy.preset.c_str(), o.episodes,
              static_cast<unsigned long long>(o.seed), o.gravity.c_str(), o.terrain.c_str());
  std::printf("  reward (eq. 4.1): mean %.2f, std %.2f (the thesis' best episode: 70.84)\n", reward, std_reward);
  std::printf("  forward %.3f m/s, heading change %+.1f deg, lateral drift %+.3f m (worst %.1f%% of the distance)\n", v, heading * 57.2957795,
              drift, 100.0 * worst_drift_ratio);
  std::printf("  falls %d; worst duty-factor error %.3f; 3+ feet down at least %.1f%% of the time\n", falls, worst_duty_error, 100.0 * min_3plus);
  std::printf("  touchdowns per CPG cycle, legs 1-6 (mean of the episodes): %s; fewest %.2f, most %.2f (regular: 0.9 .. 1.1)\n",
              per_leg(steps_by_leg, " ", "%.2f").c_str(), min_steps, max_steps);
  std::printf("  contact chatter in stance (contact lost < 20 ms), legs 1-6, per episode: %s\n", per_leg(chatter_by_leg, " ", "%.1f").c_str());
  std::printf("  mechanical power at the joints %.2f W; cost of transport %s (mean of the %d episodes that moved)\n", power, cot, cot_n);
  if (!o.command.empty()) {
    std::printf("  command %s: RMS error of the cycles' means after 1 s, mean %.4f m/s %.4f rad/s, worst %.4f m/s %.4f rad/s; "
                "the CG at most %.3f m from its start\n",
                o.command.c_str(), vx_rms, wz_rms, vx_rms_worst, wz_rms_worst, farthest);
  }
}

}  // namespace

void add_eval_command(CLI::App& app) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* cmd = app.add_subcommand(
      "eval",
      "Score a trained policy: N noise-free episodes on seeds it has not trained on, eq. 4.1's\n"
      "reward (mean and standard deviation) and the walking metrics of `boogie walk`: falls,\n"
      "forward velocity, heading and lateral drift, duty factors, feet on the ground, strides.");
  cmd->add_option("--policy", o->policy,
                  "the policy: trained (policy.bin of `boogie train`: its float network) or exported (policy.bqn of `boogie export`: "
                  "run by the firmware, int16)")->required();
  cmd->add_option("--episodes", o->episodes, "episodes, 1..10000")->capture_default_str();
  cmd->add_option("--seed", o->seed, "seed of the first episode (episode i has seed + i)")->capture_default_str();
  cmd->add_option("--gravity", o->gravity, "earth, mars, moon or m/s^2 (the default preset's controller is scaled to it)")->capture_default_str();
  cmd->add_option("--terrain", o->terrain, "the ground: flat, rough:H (random heights), steps:H (blocks across the path), mixed:H (both, H/2 each), H in metres peak to peak; or slope:DEG (uphill along +x, negative downhill)")->capture_default_str();
  cmd->add_option("--threads", o->threads, "episodes run in parallel, 1..64")->capture_default_str();
  cmd->add_option("--command", o->command,
                  "a host holds VX,WZ (m/s, rad/s) in every episode, over the wire; the report adds its tracking (the RMS error "
                  "of the cycles' means after 1 s) and how far the CG strayed from its start. Absolute: under another gravity "
                  "give the Froude-scaled values. A negative value as --command=-0.1,0");
  cmd->add_option("--duration", o->duration_s, "episode length [s]; default: the preset's (10 s)");
  cmd->add_flag("--json", o->json, "print one JSON object");
  cmd->callback([o] { run_eval(*o); });
}

}  // namespace boogie::cli
