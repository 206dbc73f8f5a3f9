#include "boogie/env/env.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <random>
#include <stdexcept>

#include "boogie/core/joint_map.hpp"

namespace boogie::env {

namespace {

constexpr double kPi = robot::kPi;

// Normalisation scales of the observation (each element then clipped to [−1, 1]).
constexpr double kPositionX_m = 5.0;     // 10 s at up to 0.5 m/s
constexpr double kPositionZ_m = 0.1;     // about the start height
constexpr double kVelocity_mps = 1.0;
constexpr double kJointRate_rad_s = 10.0;  // the joint-rate shaping's scale

double clip1(double v) { return std::isfinite(v) ? std::clamp(v, -1.0, 1.0) : 0.0; }

/// One command of the sampling's distribution.
host::HostCommand draw_command(const CommandSampling& c, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  host::HostCommand cmd{host::Action::kWalk, core::Gait::kTripod, c.vx_min_mps + (c.vx_max_mps - c.vx_min_mps) * u(rng),
                        c.wz_max_rad_s * (2.0 * u(rng) - 1.0)};
  const double kind = u(rng);
  if (kind < c.still_share) {
    cmd.vx_mps = cmd.wz_rad_s = 0.0;
  } else if (kind < c.still_share + c.spot_share) {
    cmd.vx_mps = 0.0;
  } else if (kind < c.still_share + c.spot_share + c.straight_share) {
    cmd.wz_rad_s = 0.0;
  }
  return cmd;
}

/// An episode's host: one command, and for a share of the episodes a second from U(3, 7) s on.
std::shared_ptr<const host::HostPlan> sample_commands(const CommandSampling& c, std::mt19937_64& rng, double episode_s) {
  auto plan = std::make_shared<host::HostPlan>();
  plan->script.push_back({0.0, draw_command(c, rng)});
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (u(rng) < c.change_share) {
    const double t = std::min(episode_s, 3.0 + 4.0 * u(rng));
    plan->script.push_back({std::round(t * 1000.0) / 1000.0, draw_command(c, rng)});
  }
  return plan;
}

/// SimToReal's draws for the episode of `seed`, onto its walk.
void apply_sim_to_real(const SimToReal& r, std::uint64_t seed, walk::WalkSpec& spec) {
  if (r == SimToReal{}) return;
  std::mt19937_64 rng(seed ^ 0x5152EA15ULL);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto between = [&](double lo, double hi) { return lo + (hi - lo) * u(rng); };
  plant::ServoConfig& servo = spec.plant.servo;
  if (r.real_servo) servo.use_xm540(between(11.1, 14.8));
  servo.deadband_Nm = between(0.0, r.deadband_max_Nm);
  servo.latency_s = between(0.0, r.latency_max_s);
  servo.strength *= between(1.0 - r.strength_fraction, 1.0 + r.strength_fraction);
  spec.plant.payload_fraction = between(0.0, r.payload_max);
  const double friction = between(r.friction_min, r.friction_max);
  if (r.friction_max > 0.0) spec.plant.contact.friction = friction;
  const double attitude = between(-r.imu_bias_rad, r.imu_bias_rad);
  const double rate = between(-r.imu_bias_rad, r.imu_bias_rad);
  spec.sensors.attitude_rad.bias += attitude;
  spec.sensors.angular_rate_rad_s.bias += rate;
  const double push = between(0.0, r.push_max_N);
  const double direction = between(-robot::kPi, robot::kPi);
  const double at = between(2.0, 8.0);
  if (r.push_max_N > 0.0) spec.plant.pushes.push_back({at, 0.1, push * std::cos(direction), push * std::sin(direction)});
}

}  // namespace

plant::TerrainConfig curriculum_terrain(const TerrainCurriculum& c, int level, std::uint64_t seed) {
  plant::TerrainConfig t;
  t.seed = seed;
  const double f = static_cast<double>(std::clamp(level, 0, c.levels)) / std::max(1, c.levels);
  if (f <= 0.0) return t;
  // Its own stream of the seed: the kind and the sign, nothing else drawn from it.
  std::mt19937_64 rng(seed ^ 0xC0881C0ULL);
  const double height = std::max(1e-3, f * c.max_height_m);
  switch (rng() % 5) {
    case 0: t.kind = plant::TerrainKind::kRough, t.height_m = height; break;
    case 1: t.kind = plant::TerrainKind::kSteps, t.height_m = height; break;
    case 2: t.kind = plant::TerrainKind::kSlope, t.slope_rad = f * c.max_slope_deg * robot::kDegToRad; break;
    case 3: t.kind = plant::TerrainKind::kSlope, t.slope_rad = -f * c.max_slope_deg * robot::kDegToRad; break;
    default: t.kind = plant::TerrainKind::kMixed, t.height_m = height; break;
  }
  return t;
}

int next_curriculum_level(const TerrainCurriculum& c, int level, std::optional<double> progress, bool fell) {
  if (fell || (progress && *progress < c.down_progress)) return std::max(0, level - 1);
  if (progress && *progress >= c.up_progress) return std::min(c.levels, level + 1);
  return level;
}

SimToReal SimToReal::issue22() {
  SimToReal r;
  r.real_servo = true;
  r.deadband_max_Nm = 0.05;
  r.latency_max_s = 0.01;
  r.strength_fraction = 0.15;
  r.payload_max = 0.5;
  r.friction_min = 0.4;
  r.friction_max = 1.2;
  r.imu_bias_rad = 1.0 * robot::kDegToRad;
  r.push_max_N = 10.0;
  return r;
}

namespace {

struct SpecField {
  const char* name;
  double SimToReal::*value;
  double max;
};
constexpr SpecField kSpecFields[] = {
    {"deadband_Nm", &SimToReal::deadband_max_Nm, 1.0},  {"latency_s", &SimToReal::latency_max_s, plant::ServoConfig::kMaxLatency_s},
    {"strength", &SimToReal::strength_fraction, 0.5},  {"payload", &SimToReal::payload_max, 2.0},
    {"friction_min", &SimToReal::friction_min, 2.0},   {"friction_max", &SimToReal::friction_max, 2.0},
    {"imu_bias_rad", &SimToReal::imu_bias_rad, 0.2},   {"push_N", &SimToReal::push_max_N, 100.0},
};

}  // namespace

std::string sim_to_real_spec(const SimToReal& r) {
  if (r == SimToReal{}) return "none";
  std::string out = std::string("servo=") + (r.real_servo ? "xm540" : "ideal");
  for (const SpecField& f : kSpecFields) {
    char b[32];
    const auto end = std::to_chars(b, b + sizeof b, r.*(f.value)).ptr;  // the shortest text that reads back exactly
    out += std::string(",") + f.name + "=" + std::string(b, end);
  }
  return out;
}

SimToReal parse_sim_to_real(const std::string& spec) {
  SimToReal r;
  if (spec == "none") return r;
  std::size_t at = 0;
  while (at < spec.size()) {
    const std::size_t comma = std::min(spec.find(',', at), spec.size());
    const std::string item = spec.substr(at, comma - at);
    at = comma + 1;
    const std::size_t eq = item.find('=');
    const std::string name = item.substr(0, eq);
    const std::string value = eq == std::string::npos ? std::string() : item.substr(eq + 1);
    if (name == "servo" && (value == "xm540" || value == "ideal")) {
      r.real_servo = value == "xm540";
      continue;
    }
    const SpecField* field = nullptr;
    for (const SpecField& f : kSpecFields) field = name == f.name ? &f : field;
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (field == nullptr || value.empty() || end != value.c_str() + value.size() || !(v >= 0.0 && v <= field->max)) {
      throw std::invalid_argument("sim-to-real '" + item + "': " + (field == nullptr ? "unknown field" : "out of range"));
    }
    r.*(field->value) = v;
  }
  if (r.friction_max > 0.0 && !(r.friction_min > 0.0 && r.friction_min <= r.friction_max)) {
    throw std::invalid_argument("sim-to-real: friction_min must be in (0, friction_max]");
  }
  return r;
}

EnvConfig EnvConfig::thesis() {
  EnvConfig c;
  c.walk.max_trace_samples = 0;  // training keeps no trace
  c.walk.control = core::ControllerConfig::thesis();
  c.walk.gait = core::Gait::kTripod;
  return c;
}

EnvConfig EnvConfig::project_default() {
  EnvConfig c;
  c.walk.max_trace_samples = 0;
  c.observation = Observation::kFirmware;  // so that the policy can run in the firmware
  c.residual.on = true;
  // The lags within ±15° of the aligned, and μ held at 1: the host's command sets the speed
  // through the strides (issue 21), the policy the gait's timing. μ also sets the speed (through
  // the hips' swing and the knee's lift: 0.75 walks 0.15 m/s where the command asks 0.2), and a
  // policy given μ ∈ [0.75, 1.25] learned to hold it at 0.75 for every command, walking 0.6 of
  // it (docs/MEASUREMENTS.md, "Commanding the robot"). Before the command, μ ∈ [0.75, 1.25] was
  // the policy's speed (policy_preset keeps that span for such policies).
  c.residual.mu_span = 0.0;
  c.residual.theta_span_rad = robot::kPi / 12.0;
  c.action_smoothing = 0.5;
  c.shaping.action_rate = 0.5;
  c.shaping.joint_rate = 0.05;
  c.shaping.few_feet = 5.0;
  // The initial state and the world vary with the episode's seed (thesis 4.1.1: s₀ ~ ρ): the
  // robot's sensors with their noise, ±5 % mass, ±10 % friction.
  c.randomisation.sensor_noise = true;
  c.randomisation.mass_fraction = 0.05;
  c.randomisation.friction_fraction = 0.1;
  // The policy is conditioned on the host's command, drawn per episode (issue 21).
  c.action_space = ActionSpace::kTripodCommand;
  c.commands.on = true;
  return c;
}

Env::Env(const EnvConfig& config) : config_(config) {
  if (config_.steps < 1 || config_.steps > 100000) throw std::invalid_argument("env: steps must be in 1..100000");
  const double ticks = config_.sample_s * config_.walk.control.rate_hz;
  if (!(ticks >= 1.0) || std::abs(ticks - std::round(ticks)) > 1e-9) {
    throw std::invalid_argument("env: sample_s must be a whole number of control ticks");
  }
  if (!(config_.action_smoothing > 0.0 && config_.action_smoothing <= 1.0)) throw std::invalid_argument("env: action_smoothing must be in (0, 1]");
  if (!(config_.episode_s > 0.0)) throw std::invalid_argument("env: episode_s must be positive");
  if (core::observes_command(config_.action_space) && config_.observation != Observation::kFirmware) {
    throw std::invalid_argument("env: a command-conditioned policy observes what the firmware receives");
  }
  ticks_per_step_ = static_cast<int>(std::lround(ticks));
  window_steps_ = static_cast<std::size_t>(std::max(1L, std::lround(walk::gait_cycle_s(config_.walk) / config_.sample_s)));
  config_.walk.duration_s = config_.steps * config_.sample_s;
  map_ = core::ActionMap<double>::from(config_.action_mapping());
  obs_.assign(observation_size(), 0.0);
}

Env::~Env() = default;

core::ActionMapping EnvConfig::action_mapping() const {
  core::ActionMapping m;
  m.space = action_space;
  m.residual = residual.on;
  m.mu_nominal = residual.mu_nominal;
  m.mu_span = residual.mu_span;
  m.mu_max = mu_max;
  // A lag acts through its sine and cosine: the aligned lag (3π/2 for the tripod) is −π/2, inside
  // the thesis' ±2π/3.
  m.theta_nominal_rad = std::remainder(
      walk.theta_hk_rad.value_or(core::aligned_theta_hk_rad(core::gait_pattern(walk.gait).duty_factor, walk.control.step.lift_fraction)), 2.0 * kPi);
  m.theta_span_rad = residual.theta_span_rad;
  m.theta_max_rad = theta_max_rad;
  m.smoothing = action_smoothing;
  m.period_ticks = static_cast<std::uint16_t>(std::lround(sample_s * walk.control.rate_hz));
  return m;
}

core::CpgInput<double> Env::to_cpg_input(std::span<const double> a) const { return map_.to_cpg_input(a.data()); }

const std::vector<double>& Env::reset(std::uint64_t seed) {
  walk::WalkSpec spec = config_.walk;
  const Randomisation& r = config_.randomisation;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  spec.plant.mass_scale *= 1.0 + r.mass_fraction * u(rng);
  spec.plant.contact.friction *= 1.0 + r.friction_fraction * u(rng);
  spec.plant.gravity_mps2 *= 1.0 + r.gravity_fraction * u(rng);
  if (r.sensor_noise) spec.sensors = plant::SensorConfig::realistic(seed);
  apply_sim_to_real(config_.sim_to_real, seed, spec);
  spec.plant.terrain.seed = seed;  // each episode its own ground (of the configured kind)
  if (config_.curriculum.on) spec.plant.terrain = curriculum_terrain(config_.curriculum, terrain_level_, seed);
  plan_ = spec.host;
  if (config_.commands.on && !plan_) {
    plan_ = sample_commands(config_.commands, rng, config_.steps * config_.sample_s);
    spec.host = plan_;
  }
  // The episode starts from the nominal action (a = 0 on the residual mapping, the middle of
  // the range otherwise), which is also the "previous action" of the first observation.
  action_prev_.assign(action_size(), 0.0);
  action_state_ = action_prev_;
  input_ = to_cpg_input(action_state_);
  spec.mu = input_.mu;  // every leg has the same lag at a = 0
  spec.theta_hk_rad = input_.theta_hk_rad[0];
  episode_ = spec;
  walk_ = std::make_unique<walk::Walk>(spec);
  start_m_ = walk_->state().position_m;
  window_.assign(1, Place{start_m_.x(), start_m_.y(), walk_->state().rpy_rad.z()});
  steps_ = 0;
  observe();
  return obs_;
}

double tracking_reward(const CommandReward& w, double vx, double wz_cmd, double along, double across, double wz) {
  return w.vx * (std::abs(vx) - std::abs(along - vx)) + w.wz * (std::abs(wz_cmd) - std::abs(wz - wz_cmd)) - w.lateral * across * across;
}

RewardTerms thesis_reward_terms(const RewardWeights& w, double sample_s, double episode_s, double vx_mps, double dy_m, double dz_m,
                                double pitch_rad) {
  return {w.vx * vx_mps, w.dt * sample_s / episode_s, -(w.y * dy_m * dy_m), -(w.z * dz_m * dz_m), -(w.pitch * pitch_rad * pitch_rad)};
}

StepResult Env::step(std::span<const double> action) {
  if (!walk_) throw std::logic_error("env: step before reset");
  const bool firmware_acts = config_.walk.policy != nullptr;
  if (firmware_acts ? !action.empty() : action.size() != action_size()) {
    throw std::invalid_argument(firmware_acts ? "env: the firmware runs the policy: step with no action" : "env: the action has the wrong size");
  }
  StepResult result;
  double rate_sq = 0.0;  // the firmware's own actions are not seen here: no action-rate shaping then
  if (!firmware_acts) {
    std::vector<double> a(action.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      a[i] = clip1(action[i]);
      rate_sq += (a[i] - action_prev_[i]) * (a[i] - action_prev_[i]);
      action_state_[i] += config_.action_smoothing * (a[i] - action_state_[i]);
    }
    action_prev_ = a;
    input_ = to_cpg_input(action_state_);
    walk_->set_input(input_);
  }
  const double t0_s = static_cast<double>(walk_->ticks_done()) / config_.walk.control.rate_hz;
  const double x0 = walk_->state().position_m.x();
  int ticks = 0;
  double joint_rate_sq = 0.0;
  int few_feet_ticks = 0;
  while (ticks < ticks_per_step_ && !walk_->ended()) {
    walk_->tick();  // false once this tick ended the walk
    ++ticks;
    int down = 0;
    for (bool c : walk_->state().foot_contact) down += c ? 1 : 0;
    few_feet_ticks += down < 3 ? 1 : 0;
  }
  ++steps_;
  const plant::PlantState& s = walk_->state();
  for (double qd : s.qd_rad_s) joint_rate_sq += (qd / kJointRate_rad_s) * (qd / kJointRate_rad_s);
  const double dt_s = std::max(1, ticks) / config_.walk.control.rate_hz;
  const double vx = (s.position_m.x() - x0) / dt_s;
  const RewardWeights& w = config_.reward;
  const double dy = s.position_m.y() - start_m_.y();
  const double dz = s.position_m.z() - start_m_.z();
  const double pitch = s.rpy_rad.y();
  result.terms = thesis_reward_terms(w, config_.sample_s, config_.episode_s, vx, dy, dz, pitch);
  result.thesis_reward = result.terms.sum();
  double task = result.thesis_reward;
  // The window: the trunk's place now, yaw unwrapped from the last, at most a cycle's steps back.
  const Place last = window_.back();
  window_.push_back({s.position_m.x(), s.position_m.y(), last.yaw_rad + std::remainder(s.rpy_rad.z() - last.yaw_rad, 2.0 * kPi)});
  if (window_.size() > window_steps_ + 1) window_.pop_front();
  if (const auto c = command_at(t0_s)) {  // tracking in place of eq. 4.1's forward and lateral terms
    const Place& from = window_.front();
    const Place& to = window_.back();
    const double span_s = static_cast<double>(window_.size() - 1) * config_.sample_s;
    const double wz = (to.yaw_rad - from.yaw_rad) / span_s;
    const double heading = 0.5 * (from.yaw_rad + to.yaw_rad);
    const double dx = (to.x_m - from.x_m) / span_s;
    const double dy_v = (to.y_m - from.y_m) / span_s;
    const double along = dx * std::cos(heading) + dy_v * std::sin(heading);
    const double across = -dx * std::sin(heading) + dy_v * std::cos(heading);
    task = tracking_reward(config_.command_reward, c->vx_mps, c->wz_rad_s, along, across, wz) + result.terms.alive + result.terms.height +
           result.terms.pitch;
  }
  result.reward = task - config_.shaping.action_rate * rate_sq -
                  config_.shaping.joint_rate * joint_rate_sq / static_cast<double>(robot::kNumJoints) -
                  config_.shaping.few_feet * static_cast<double>(few_feet_ticks) / std::max(1, ticks);
  result.terminal = walk_->done_reason().has_value();
  if (!firmware_acts) {
    result.action = action_prev_;
  } else if (const auto c = walk_->control(); c && c->actions_done > 0) {
    result.action.assign(c->action.begin(), c->action.begin() + static_cast<std::ptrdiff_t>(c->action_size));
  }
  result.done = walk_->ended() || steps_ >= config_.steps;
  observe();
  return result;
}

void Env::observe() {
  const plant::SensorReadings& r = walk_->reading();
  std::size_t k = 0;
  if (config_.observation == Observation::kThesis) {
    obs_[k++] = clip1((r.position_m.x() - start_m_.x()) / kPositionX_m);
    obs_[k++] = clip1((r.position_m.y() - start_m_.y()) / config_.walk.done.max_lateral_m);
    obs_[k++] = clip1((r.position_m.z() - start_m_.z()) / kPositionZ_m);
    for (int i = 0; i < 3; ++i) obs_[k++] = clip1(r.velocity_mps[i] / kVelocity_mps);
    // The rest as the firmware's, from the readings themselves (the thesis' had no wire).
    core::JointSensors<double> joints;
    core::BodySensors<double> body;
    for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
      joints.q_rad[j] = r.q_rad[j];
      joints.qd_rad_s[j] = r.qd_rad_s[j];
      body.tau_Nm[j] = r.tau_Nm[j];
    }
    for (int i = 0; i < 3; ++i) {
      body.rpy_rad[static_cast<std::size_t>(i)] = r.rpy_rad[i];
      body.rate_rad_s[static_cast<std::size_t>(i)] = r.angular_rate_rad_s[i];
    }
    body.contact = r.foot_contact;
    core::observe(joints, body, config_.action_space, action_prev_.data(), obs_.data() + k);
    return;
  }
  // What the firmware's policy sees: its view of the wire.
  const walk::FirmwareView& v = walk_->firmware_view();
  core::observe(v.joints, v.body, config_.action_space, action_prev_.data(), obs_.data(), v.command);
}

std::optional<host::HostCommand> Env::command_at(double t_s) const {
  if (!plan_ || plan_->script.empty()) return std::nullopt;
  std::size_t i = 0;
  while (i + 1 < plan_->script.size() && plan_->script[i + 1].t_s <= t_s + 1e-12) ++i;
  host::HostCommand c = plan_->script[i].command;
  if (c.action != host::Action::kWalk) c.vx_mps = c.wz_rad_s = 0.0;
  return c;
}

walk::WalkResult Env::finish() {
  if (!walk_) throw std::logic_error("env: finish before reset");
  walk::WalkResult r = walk_->finish();
  walk_.reset();
  return r;
}

}  // namespace boogie::env
