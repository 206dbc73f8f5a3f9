// `boogie eval`: a policy (or a constant action) over N episodes of one world, scored.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "options.hpp"
#include "policy_run.hpp"
#include "train_command.hpp"

namespace boogie::cli {

namespace {

struct EvalOptions {
  std::string policy;
  std::string action;  ///< A1,A2,..: no policy, this action every step
  int episodes = 20;
  std::uint64_t seed = 1000;
  std::string gravity = "earth";
  WorldOptions world;
  std::string reflex = "preset";
  int threads = 2;
  bool json = false;
  std::string command;      ///< VX,WZ held by a host; empty: none (the firmware's start command)
  double duration_s = 0.0;  ///< 0: the preset's episode
};

/// An action component this close to ±1 is at its bound.
constexpr double kAtBound = 0.99;
/// An episode under a moving command succeeds when it does not fall and gets at least this share
/// of the way the command would have taken it (legged_gym's curriculum rule: under half fails).
constexpr double kMinProgress = 0.5;

struct EvalEpisode {
  std::uint64_t seed = 0;
  double reward = 0.0;
  walk::WalkSummary s;
  std::vector<int> at_bound;  ///< per action component: steps it ended at a bound
  int steps = 0;              ///< steps with an action in force
};

template <class Get>
double mean_of(const std::vector<EvalEpisode>& v, Get get) {
  double sum = 0.0;
  for (const EvalEpisode& e : v) sum += get(e);
  return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
}

std::vector<double> parse_action(const std::string& text, std::size_t size) {
  std::vector<double> a;
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t comma = std::min(text.find(',', at), text.size());
    const std::optional<double> v = parse_number(std::string_view(text).substr(at, comma - at));
    if (!v || !(*v >= -1.0 && *v <= 1.0)) {
      throw std::runtime_error("--action '" + text + "': expected " + std::to_string(size) + " numbers in [-1, 1], comma-separated");
    }
    a.push_back(*v);
    at = comma + 1;
  }
  if (a.size() != size) throw std::runtime_error("--action '" + text + "': expected " + std::to_string(size) + " numbers, got " + std::to_string(a.size()));
  return a;
}

/// The episodes of `o` in its one engine, scored: the report `--json` prints.
nlohmann::ordered_json evaluate(const EvalOptions& o) {
  if (o.episodes < 1 || o.episodes > 10000) throw std::runtime_error("--episodes must be in 1..10000");
  if (o.threads < 1 || o.threads > 64) throw std::runtime_error("--threads must be in 1..64");
  if (o.policy.empty() == o.action.empty()) throw std::runtime_error("give --policy or --action (a constant action, no policy), one of them");
  // A trained policy runs as a float network in the training environment; an exported one in
  // the firmware (its int16 inference, 20 Hz in the 1 kHz tick), in the same environment; a
  // constant action in the default preset's environment, as the shipped policy's actions map.
  const bool exported = !o.policy.empty() && is_exported_policy(o.policy);
  const std::shared_ptr<const fw::QuantisedPolicy> blob = exported ? load_exported_policy(o.policy) : nullptr;
  train::Policy policy;
  if (!o.policy.empty() && !exported) {
    policy = train::load_policy(o.policy);
  } else {
    policy.preset = "default";
    policy.action_space = blob ? blob->mapping.space : core::ActionSpace::kTripodCommand;
  }
  const env::EnvConfig preset = train::env_preset(policy.preset);
  walk::WalkSpec world = preset.walk;
  world.plant.gravity_mps2 = parse_gravity_option(o.gravity);
  apply_world_options(o.world, o.seed, world.plant);
  apply_reflex_option(o.reflex, world.control.reflex);
  world.control = controller_for_gravity(policy.preset, world.control, world.plant.gravity_mps2, o.gravity);
  if (!(o.duration_s >= 0.0 && o.duration_s <= 3600.0)) throw std::runtime_error("--duration must be in (0, 3600] s");
  world.duration_s = o.duration_s > 0.0 ? o.duration_s : preset.steps * preset.sample_s;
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
  const std::vector<double> constant = o.action.empty() ? std::vector<double>{} : parse_action(o.action, env::action_size(config.action_space));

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
          const auto count = [&e](const std::vector<double>& action) {
            e.at_bound.resize(action.size());
            for (std::size_t k = 0; k < action.size(); ++k) e.at_bound[k] += std::abs(action[k]) >= kAtBound ? 1 : 0;
            ++e.steps;
          };
          // A constant action, or the firmware's own policy, from the env; a trained one here.
          const PolicyRun run = !constant.empty() || exported ? run_fixed_action(env, e.seed, constant, count) : run_policy(env, policy, e.seed, count);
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
  int falls = 0, successes = 0, stumbled = 0;
  double worst_duty_error = 0.0, min_3plus = 1.0, worst_drift_ratio = 0.0, min_steps = 1e9, max_steps = 0.0, progress_sum = 0.0;
  int progress_n = 0;
  std::array<double, robot::kNumLegs> steps_by_leg{};    // touchdowns per cycle, mean over the episodes
  std::array<double, robot::kNumLegs> chatter_by_leg{};  // contact chatter per episode, mean
  std::vector<double> at_bound_share;
  int action_steps = 0;
  for (const EvalEpisode& e : episodes) {
    const bool fell = e.s.fell || e.s.done_reason.has_value();
    falls += fell ? 1 : 0;
    stumbled += e.s.leg_contact_s > 0.0 ? 1 : 0;
    const std::optional<double> got = walk::command_progress(e.s);
    if (got) progress_sum += *got, ++progress_n;
    successes += !fell && got.value_or(1.0) >= kMinProgress ? 1 : 0;
    for (double d : e.s.duty_factor) worst_duty_error = std::max(worst_duty_error, std::abs(d - 0.5));
    min_3plus = std::min(min_3plus, e.s.stance_3plus_fraction);
    worst_drift_ratio = std::max(worst_drift_ratio, e.s.distance_m > 0 ? std::abs(e.s.lateral_drift_m) / e.s.distance_m : 1.0);
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      min_steps = std::min(min_steps, e.s.touchdowns_per_cycle[leg]);
      max_steps = std::max(max_steps, e.s.touchdowns_per_cycle[leg]);
      steps_by_leg[leg] += e.s.touchdowns_per_cycle[leg] / static_cast<double>(episodes.size());
      chatter_by_leg[leg] += e.s.contact_chatter[leg] / static_cast<double>(episodes.size());
    }
    at_bound_share.resize(std::max(at_bound_share.size(), e.at_bound.size()));
    for (std::size_t k = 0; k < e.at_bound.size(); ++k) at_bound_share[k] += e.at_bound[k];
    action_steps += e.steps;
  }
  for (double& s : at_bound_share) s /= std::max(1, action_steps);
  // A regular gait: every foot steps once a cycle, no foot skips one or steps twice.
  const bool one_step_per_cycle = min_steps >= 0.9 && max_steps <= 1.1;
  const bool tripod = preset.walk.gait == core::Gait::kTripod;
  // Under a command: each episode's tracking of it (whole cycles after 1 s) and how far it strayed.
  double vx_rms = 0.0, wz_rms = 0.0, vx_rms_worst = 0.0, wz_rms_worst = 0.0, farthest = 0.0, vx_mean = 0.0, wz_mean = 0.0;
  for (const EvalEpisode& e : episodes) {
    farthest = std::max(farthest, e.s.max_distance_from_start_m);
    if (e.s.command_tracking.empty() || !e.s.command_tracking.front().vx_rms_error_mps) continue;
    const walk::CommandTracking& t = e.s.command_tracking.front();
    const double n = static_cast<double>(episodes.size());
    vx_rms += *t.vx_rms_error_mps / n;
    wz_rms += *t.wz_rms_error_rad_s / n;
    vx_rms_worst = std::max(vx_rms_worst, *t.vx_rms_error_mps);
    wz_rms_worst = std::max(wz_rms_worst, *t.wz_rms_error_rad_s);
    vx_mean += t.vx_mean_mps.value_or(0.0) / n;
    wz_mean += t.wz_mean_rad_s.value_or(0.0) / n;
  }
  // Energy: the mean power, and the cost of transport of the episodes that moved.
  double cot_sum = 0.0;
  int cot_n = 0;
  for (const EvalEpisode& e : episodes) {
    if (!e.s.cost_of_transport) continue;
    cot_sum += *e.s.cost_of_transport;
    ++cot_n;
  }
  const auto legs = [](const std::array<double, robot::kNumLegs>& v) { return nlohmann::ordered_json(std::vector<double>(v.begin(), v.end())); };
  nlohmann::ordered_json j = {
      {"policy", o.policy.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(o.policy)},
      {"action", o.action.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(constant)},
      {"preset", policy.preset},
      {"gravity", o.gravity},
      {"terrain", o.world.terrain},
      {"world", describe_world(o.world)},
      {"physics", o.world.physics},
      {"episodes", o.episodes},
      {"first_seed", o.seed},
      {"reward_mean", reward},
      {"reward_std", std_reward},
      {"falls", falls},
      {"successes", successes},
      {"success_rate", static_cast<double>(successes) / static_cast<double>(episodes.size())},
      {"mean_progress", progress_n > 0 ? nlohmann::ordered_json(progress_sum / progress_n) : nlohmann::ordered_json(nullptr)},
      {"stumbled_episodes", stumbled},
      {"mean_leg_contact_s", mean_of(episodes, [](const EvalEpisode& e) { return e.s.leg_contact_s; })},
      {"mean_forward_velocity_mps", mean_of(episodes, [](const EvalEpisode& e) { return e.s.mean_forward_velocity_mps; })},
      {"mean_heading_change_rad", mean_of(episodes, [](const EvalEpisode& e) { return e.s.heading_change_rad; })},
      {"mean_lateral_drift_m", mean_of(episodes, [](const EvalEpisode& e) { return e.s.lateral_drift_m; })},
      {"worst_lateral_drift_ratio", worst_drift_ratio},
      {"worst_duty_factor_error", worst_duty_error},
      {"min_stance_3plus_fraction", min_3plus},
      {"min_touchdowns_per_cycle", min_steps},
      {"max_touchdowns_per_cycle", max_steps},
      {"touchdowns_per_cycle_by_leg", legs(steps_by_leg)},
      {"contact_chatter_by_leg", legs(chatter_by_leg)},
      {"action_at_bounds", at_bound_share.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(at_bound_share)},
      {"criteria",
       {{"no_falls", falls == 0},
        {"reward_above_70_84", reward > 70.84},
        {"touchdowns_per_cycle_0_9_to_1_1", one_step_per_cycle},
        {"duty_0_5_within_0_1", tripod && worst_duty_error <= 0.1},
        {"three_feet_95_percent", min_3plus >= 0.95},
        {"drift_under_10_percent", worst_drift_ratio < 0.1}}},
      {"mean_mechanical_power_W", mean_of(episodes, [](const EvalEpisode& e) { return e.s.mean_mechanical_power_W; })},
      {"cost_of_transport", cot_n > 0 ? nlohmann::ordered_json(cot_sum / cot_n) : nlohmann::ordered_json(nullptr)},
      {"cost_of_transport_episodes", cot_n},
      {"command_tracking", o.command.empty() ? nlohmann::ordered_json(nullptr)
                                             : nlohmann::ordered_json{{"command", o.command},
                                                              {"vx_mean_mps", vx_mean},
                                                              {"wz_mean_radps", wz_mean},
                                                              {"vx_rms_error_mps", vx_rms},
                                                              {"wz_rms_error_radps", wz_rms},
                                                              {"worst_vx_rms_error_mps", vx_rms_worst},
                                                              {"worst_wz_rms_error_radps", wz_rms_worst},
                                                              {"max_distance_from_start_m", farthest}}},
  };
  return j;
}

/// `evaluate`'s report as text.
void print_report(const EvalOptions& o, const nlohmann::ordered_json& j) {
  const auto per_leg = [](const nlohmann::ordered_json& v, const char* format) {
    std::string out;
    char b[32];
    for (std::size_t leg = 0; leg < v.size(); ++leg) {
      std::snprintf(b, sizeof b, format, v[leg].get<double>());
      out += (leg ? " " : "") + std::string(b);
    }
    return out;
  };
  const int successes = j["successes"].get<int>();
  const bool moving = !j["mean_progress"].is_null();
  std::printf("%s (preset %s), %d episodes from seed %llu, %s gravity, %s\n",
              o.policy.empty() ? ("constant action " + o.action).c_str() : ("policy " + o.policy).c_str(), j["preset"].get<std::string>().c_str(),
              o.episodes, static_cast<unsigned long long>(o.seed), o.gravity.c_str(), j["world"].get<std::string>().c_str());
  std::printf("  success %d of %d (%.0f %%: no fall%s); falls %d; stumbled (a leg touched the ground) in %d\n", successes, o.episodes,
              100.0 * successes / o.episodes, moving ? ", half the commanded way or more" : "", j["falls"].get<int>(), j["stumbled_episodes"].get<int>());
  if (moving) std::printf("  got %.0f %% of the way the command would have taken it, on average\n", 100.0 * j["mean_progress"].get<double>());
  std::printf("  reward (eq. 4.1): mean %.2f, std %.2f (the thesis' best episode: 70.84)\n", j["reward_mean"].get<double>(), j["reward_std"].get<double>());
  std::printf("  forward %.3f m/s, heading change %+.1f deg, lateral drift %+.3f m (worst %.1f%% of the distance)\n", j["mean_forward_velocity_mps"].get<double>(),
              j["mean_heading_change_rad"].get<double>() * 57.2957795, j["mean_lateral_drift_m"].get<double>(), 100.0 * j["worst_lateral_drift_ratio"].get<double>());
  std::printf("  worst duty-factor error %.3f; 3+ feet down at least %.1f%% of the time\n", j["worst_duty_factor_error"].get<double>(),
              100.0 * j["min_stance_3plus_fraction"].get<double>());
  std::printf("  touchdowns per CPG cycle, legs 1-6 (mean of the episodes): %s; fewest %.2f, most %.2f (regular: 0.9 .. 1.1)\n",
              per_leg(j["touchdowns_per_cycle_by_leg"], "%.2f").c_str(), j["min_touchdowns_per_cycle"].get<double>(), j["max_touchdowns_per_cycle"].get<double>());
  std::printf("  contact chatter in stance (contact lost < 20 ms), legs 1-6, per episode: %s\n", per_leg(j["contact_chatter_by_leg"], "%.1f").c_str());
  if (!j["action_at_bounds"].is_null()) {
    std::string shares;
    char b[32];
    for (const auto& share : j["action_at_bounds"]) std::snprintf(b, sizeof b, " %.0f%%", 100.0 * share.get<double>()), shares += b;
    std::printf("  actions at a bound (|a| >= %.2f), share of the steps:%s\n", kAtBound, shares.c_str());
  }
  char cot[32] = "none";
  if (!j["cost_of_transport"].is_null()) std::snprintf(cot, sizeof cot, "%.3f", j["cost_of_transport"].get<double>());
  std::printf("  mechanical power at the joints %.2f W; cost of transport %s (mean of the %d episodes that moved)\n",
              j["mean_mechanical_power_W"].get<double>(), cot, j["cost_of_transport_episodes"].get<int>());
  if (!j["command_tracking"].is_null()) {
    const auto& t = j["command_tracking"];
    std::printf("  command %s: RMS error of the cycles' means after 1 s, mean %.4f m/s %.4f rad/s, worst %.4f m/s %.4f rad/s; "
                "the CG at most %.3f m from its start\n",
                o.command.c_str(), t["vx_rms_error_mps"].get<double>(), t["wz_rms_error_radps"].get<double>(), t["worst_vx_rms_error_mps"].get<double>(),
                t["worst_wz_rms_error_radps"].get<double>(), t["max_distance_from_start_m"].get<double>());
  }
}

/// One engine, or (`--physics both`) each on the same seeds and the second beside the first:
/// sim-to-sim, a policy scored in the engine it was not trained in.
void run_eval(const EvalOptions& o) {
  if (o.world.physics != "both") {
    const nlohmann::ordered_json j = evaluate(o);
    if (o.json) std::printf("%s\n", j.dump(2).c_str());
    else print_report(o, j);
    return;
  }
  nlohmann::ordered_json both;
  for (const char* engine : {"ode", "mujoco"}) {
    EvalOptions one = o;
    one.world.physics = engine;
    both[engine] = evaluate(one);
    if (!o.json) print_report(one, both[engine]);
  }
  const double ode = both["ode"]["reward_mean"].get<double>();
  const double mujoco = both["mujoco"]["reward_mean"].get<double>();
  both["sim_to_sim"] = {{"reward_mujoco_over_ode", ode != 0.0 ? nlohmann::ordered_json(mujoco / ode) : nlohmann::ordered_json(nullptr)},
                        {"falls_ode", both["ode"]["falls"]},
                        {"falls_mujoco", both["mujoco"]["falls"]}};
  if (o.json) {
    std::printf("%s\n", both.dump(2).c_str());
    return;
  }
  std::printf("sim-to-sim: reward in MuJoCo %.2f, in ODE %.2f (%+.1f %%); falls %d in MuJoCo, %d in ODE\n", mujoco, ode,
              ode != 0.0 ? 100.0 * (mujoco - ode) / std::abs(ode) : 0.0, both["mujoco"]["falls"].get<int>(), both["ode"]["falls"].get<int>());
}

}  // namespace

void add_eval_command(CLI::App& app) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* cmd = app.add_subcommand(
      "eval",
      "Score a trained policy, or a constant action: N noise-free episodes on seeds it has not\n"
      "trained on, in one world (gravity, ground, servos, load). Reports the successes (no fall\n"
      "and, under a moving command, half the way it commanded or more), eq. 4.1's reward (mean\n"
      "and standard deviation), the walking metrics of `boogie walk` (falls, velocity, drift, duty\n"
      "factors, feet on the ground, strides), the share of steps each action sat at its bound, and\n"
      "under --command its tracking. tools/scripts/terrain-acceptance.py runs it over every condition.");
  cmd->add_option("--policy", o->policy,
                  "the policy: trained (policy.bin of `boogie train`: its float network) or exported (policy.bqn of `boogie export`: "
                  "run by the firmware, int16)");
  cmd->add_option("--action", o->action,
                  "no policy: this action (A1,A2,A3 in [-1, 1], the default preset's tripod: mu, the even and the odd legs' lag) every "
                  "step; a sweep over it finds the best fixed setting. Negative values as --action=-1,-1,-1");
  cmd->add_option("--episodes", o->episodes, "episodes, 1..10000")->capture_default_str();
  cmd->add_option("--seed", o->seed, "seed of the first episode (episode i has seed + i, its ground too)")->capture_default_str();
  cmd->add_option("--gravity", o->gravity, "earth, mars, moon or m/s^2 (the default preset's controller is scaled to it)")->capture_default_str();
  add_world_options(*cmd, o->world);
  cmd->get_option("--physics")->description("the engine: ode (the reference), mujoco, or both (each on the same seeds, and the second "
                                            "beside the first: sim-to-sim; --json nests the reports under \"ode\" and \"mujoco\")");
  add_reflex_option(*cmd, o->reflex);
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
