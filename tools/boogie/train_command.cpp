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
  // The training world: its engine, its ground and the sim-to-real ranges (a checkpoint keeps them).
  std::string physics = "ode";
  std::string terrain = "flat";
  bool curriculum = false;
  bool sim2real = false;
  bool rand_servo = false;
  std::optional<double> rand_deadband_Nm, rand_latency_ms, rand_strength, rand_payload, rand_imu_bias_deg, rand_push_N;
  std::string rand_friction;  ///< LO,HI
  bool world_given = false;   ///< any of them but --physics was given
  bool physics_given = false;
};

/// The options' training world onto `env` (an error naming the option that is bad).
void apply_training_world(const TrainOptions& o, env::EnvConfig& env) {
  if (o.curriculum && o.terrain != "flat") throw std::runtime_error("--curriculum chooses each episode's ground: leave --terrain out");
  env.walk.plant.physics = parse_physics_option(o.physics);
  env.walk.plant.terrain = parse_terrain_option(o.terrain, 0);
  env.curriculum.on = o.curriculum;
  env::SimToReal r = o.sim2real ? env::SimToReal::issue22() : env::SimToReal{};
  r.real_servo = r.real_servo || o.rand_servo;
  const auto take = [](const std::optional<double>& v, double scale, double lo, double hi, const char* name, double& into) {
    if (!v) return;
    if (!(*v >= lo && *v <= hi)) {
      char why[96];
      std::snprintf(why, sizeof why, "%s must be in [%g, %g]", name, lo, hi);
      throw std::runtime_error(why);
    }
    into = *v * scale;
  };
  take(o.rand_deadband_Nm, 1.0, 0.0, 1.0, "--rand-deadband-Nm", r.deadband_max_Nm);
  take(o.rand_latency_ms, 1e-3, 0.0, 50.0, "--rand-latency-ms", r.latency_max_s);
  take(o.rand_strength, 1.0, 0.0, 0.5, "--rand-strength", r.strength_fraction);
  take(o.rand_payload, 1.0, 0.0, 2.0, "--rand-payload", r.payload_max);
  take(o.rand_imu_bias_deg, robot::kDegToRad, 0.0, 10.0, "--rand-imu-bias-deg", r.imu_bias_rad);
  take(o.rand_push_N, 1.0, 0.0, 100.0, "--rand-push-N", r.push_max_N);
  if (!o.rand_friction.empty()) {
    const std::size_t comma = o.rand_friction.find(',');
    const std::optional<double> lo = parse_number(std::string_view(o.rand_friction).substr(0, comma));
    const std::optional<double> hi = comma == std::string::npos ? std::nullopt : parse_number(std::string_view(o.rand_friction).substr(comma + 1));
    if (!lo || !hi || !(*lo >= 0.1 && *lo <= *hi && *hi <= 2.0)) {
      throw std::runtime_error("--rand-friction '" + o.rand_friction + "': expected LO,HI with 0.1 <= LO <= HI <= 2");
    }
    r.friction_min = *lo;
    r.friction_max = *hi;
  }
  env.sim_to_real = r;
}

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
    if (o.world_given) throw std::runtime_error("--terrain, --sim2real and --rand-* are the run's: --resume " + o.resume + " keeps the world it began with");
    dir = o.resume;
    trainer = train::Trainer::resume(dir, o.episodes);
    if (o.physics_given) {  // fine-tuning: the run goes on in the engine given
      const plant::Physics physics = parse_physics_option(o.physics);
      if (physics != trainer->preset().env.walk.plant.physics) {
        trainer->set_provenance(trainer->policy().provenance + "; fine-tuned in " + plant::physics_name(physics) + " from episode " +
                                std::to_string(trainer->episodes_done()));
        trainer->set_physics(physics);
      }
    }
  } else {
    dir = o.out;
    if (std::filesystem::exists(dir / "checkpoint.bin")) {
      throw std::runtime_error("'" + dir.string() + "' already holds a training run (checkpoint.bin): --resume " + dir.string() + " continues it, or choose another --out");
    }
    const std::string algo_name = o.algo.empty() ? (o.preset == "thesis" ? "ddpg" : "td3") : o.algo;
    const train::Algo algo = parse_algo(algo_name);
    train::TrainPreset preset = train::train_preset(o.preset, algo);
    apply_training_world(o, preset.env);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw std::runtime_error("cannot create --out '" + dir.string() + "': " + ec.message());
    trainer = std::make_unique<train::Trainer>(preset, algo, threads, o.seed, o.episodes > 0 ? o.episodes : preset.max_episodes);
    trainer->set_provenance("boogie train --preset " + o.preset + " --algo " + algo_name + " --seed " + std::to_string(o.seed) +
                            " --threads " + std::to_string(threads) + " --episodes " + std::to_string(trainer->max_episodes()) +
                            "; physics " + plant::physics_name(preset.env.walk.plant.physics) + ", terrain " + train::training_terrain(preset.env) + ", sim-to-real " +
                            env::sim_to_real_spec(preset.env.sim_to_real) +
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
  std::fprintf(stderr, "training: preset %s, %s, %d episodes of %d steps, %s; physics %s, terrain %s, sim-to-real %s\n", trainer->preset().name.c_str(),
               trainer->algo() == train::Algo::kTd3 ? "TD3" : "DDPG", total, trainer->preset().env.steps,
               first > 0 ? ("resuming after episode " + std::to_string(first)).c_str() : "from scratch",
               plant::physics_name(trainer->preset().env.walk.plant.physics), train::training_terrain(trainer->preset().env).c_str(), env::sim_to_real_spec(trainer->preset().env.sim_to_real).c_str());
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
      std::fprintf(stderr, "  episode %d/%d  %.0f steps/s  reward %.2f  mean100 %.2f  eval %s  %sETA %s\n", e.episode, total, steps_per_s, e.reward,
                   e.mean_reward_100, eval, trainer->preset().env.curriculum.on ? ("terrain level " + std::to_string(e.terrain_level) + "  ").c_str() : "",
                   fmt_time(per_episode * (total - e.episode)).c_str());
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
  const auto world = [o](const std::string&) { o->world_given = true; };
  cmd->add_option("--physics", o->physics,
                  "the engine every episode runs in: ode (the reference) or mujoco (the same robot in MuJoCo 2.2, faster; "
                  "docs/ARCHITECTURE.md, \"Two physics engines\"). With --resume: the run goes on in this engine (fine-tuning)")
      ->capture_default_str()
      ->each([o](const std::string&) { o->physics_given = true; });
  cmd->add_option("--terrain", o->terrain, "the ground of every episode (each its own, from the episode's seed): flat, rough:H, steps:H, mixed:H or slope:DEG")
      ->capture_default_str()
      ->each(world);
  cmd->add_flag("--curriculum", o->curriculum,
                "a terrain curriculum: level 0 flat, each level 1..10 a tenth of the way to 4 cm rough, blocks or mixed ground and "
                "25 deg slopes; up a level after an episode that got 80 % of its commanded way, down one under 50 % or on a fall "
                "(metrics.csv's terrain_level, the training figure's right axis)")
      ->each(world);
  cmd->add_flag("--sim2real", o->sim2real,
                "randomise every episode over issue 22's ranges: XM540 servos at 11.1-14.8 V, deadband to 0.05 N.m, latency to 10 ms, "
                "strength +-15 %, payload to +50 %, friction 0.4-1.2, IMU bias to 1 deg, a push to 10 N (a --rand-* option replaces its range)")
      ->each(world);
  cmd->add_flag("--rand-servo", o->rand_servo, "XM540 servos at U(11.1, 14.8) V")->each(world);
  cmd->add_option("--rand-deadband-Nm", o->rand_deadband_Nm, "a servo deadband U(0, MAX) N.m")->each(world);
  cmd->add_option("--rand-latency-ms", o->rand_latency_ms, "command latency U(0, MAX) ms")->each(world);
  cmd->add_option("--rand-strength", o->rand_strength, "the servos' stall torque x U(1 - F, 1 + F)")->each(world);
  cmd->add_option("--rand-payload", o->rand_payload, "a load U(0, MAX) x the robot's mass")->each(world);
  cmd->add_option("--rand-friction", o->rand_friction, "the ground's friction U(LO, HI), as LO,HI")->each(world);
  cmd->add_option("--rand-imu-bias-deg", o->rand_imu_bias_deg, "the IMU's attitude bias U(+-MAX) deg")->each(world);
  cmd->add_option("--rand-push-N", o->rand_push_N, "a horizontal push of U(0, MAX) N in a random direction for 0.1 s at U(2, 8) s")->each(world);
  cmd->add_option("--worker-fault", o->worker_fault,
                  "under mpirun, to test the fault tolerance: RANK:exit@N (the rank kills itself at its N-th episode) or "
                  "RANK:delay=S[@N] (it answers S seconds late, from its N-th episode on)");
  cmd->callback([o] { run_train(*o); });
}

}  // namespace boogie::cli
