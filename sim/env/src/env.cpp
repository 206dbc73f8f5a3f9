#include "boogie/env/env.hpp"

#include <algorithm>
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
constexpr double kRate_rad_s = 5.0;      // trunk rates
constexpr double kJointRate_rad_s = 10.0;

double clip1(double v) { return std::isfinite(v) ? std::clamp(v, -1.0, 1.0) : 0.0; }

bool is_even_leg(std::size_t leg) { return leg % 2 == 1; }  // legs 2, 4, 6 (numbered from 1)

}  // namespace

std::size_t action_size(ActionSpace a) { return a == ActionSpace::kFull ? 1 + robot::kNumLegs : 3; }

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
  c.residual.on = true;
  // μ in [0.75, 1.25] and the lags within ±15° of the aligned: measured with the fixed CPG,
  // μ = 1.25 walks 0.295 m/s with 3+ feet down 93.6 % of the time, μ = 1.5 0.362 m/s but only
  // 64.8 % (the strides outgrow the stance overlap): the range holds the regular gaits.
  c.residual.mu_span = 0.25;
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
  ticks_per_step_ = static_cast<int>(std::lround(ticks));
  config_.walk.duration_s = config_.steps * config_.sample_s;
  // A lag acts through its sine and cosine: the aligned lag (3π/2 for the tripod) is −π/2, inside
  // the thesis' ±2π/3.
  theta_nominal_rad_ = std::remainder(
      config_.walk.theta_hk_rad.value_or(core::aligned_theta_hk_rad(core::gait_pattern(config_.walk.gait).duty_factor, config_.walk.control.step.lift_fraction)),
      2.0 * kPi);
  obs_.assign(observation_size(), 0.0);
}

Env::~Env() = default;

core::CpgInput<double> Env::to_cpg_input(std::span<const double> a) const {
  core::CpgInput<double> in{};
  const auto theta_of = [&](double v) {
    const double theta = config_.residual.on ? theta_nominal_rad_ + v * config_.residual.theta_span_rad : v * config_.theta_max_rad;
    return std::clamp(theta, -config_.theta_max_rad, config_.theta_max_rad);
  };
  const double mu = config_.residual.on ? config_.residual.mu_nominal + a[0] * config_.residual.mu_span : 0.5 * (a[0] + 1.0) * config_.mu_max;
  in.mu = std::clamp(mu, 0.0, config_.mu_max);
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    const double v = config_.action_space == ActionSpace::kFull ? a[1 + leg] : (is_even_leg(leg) ? a[1] : a[2]);
    in.theta_hk_rad[leg] = theta_of(v);
  }
  return in;
}

const std::vector<double>& Env::reset(std::uint64_t seed) {
  walk::WalkSpec spec = config_.walk;
  const Randomisation& r = config_.randomisation;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  spec.plant.mass_scale *= 1.0 + r.mass_fraction * u(rng);
  spec.plant.contact.friction *= 1.0 + r.friction_fraction * u(rng);
  spec.plant.gravity_mps2 *= 1.0 + r.gravity_fraction * u(rng);
  if (r.sensor_noise) spec.sensors = plant::SensorConfig::realistic(seed);
  if (r.rough_terrain) {
    spec.plant.terrain.kind = plant::TerrainKind::kRough;
    spec.plant.terrain.seed = seed;
  }
  // The episode starts from the nominal action (a = 0 on the residual mapping, the middle of
  // the range otherwise), which is also the "previous action" of the first observation.
  action_prev_.assign(action_size(), 0.0);
  action_state_ = action_prev_;
  input_ = to_cpg_input(action_state_);
  spec.mu = input_.mu;  // every leg has the same lag at a = 0
  spec.theta_hk_rad = input_.theta_hk_rad[0];
  walk_ = std::make_unique<walk::Walk>(spec);
  start_m_ = walk_->state().position_m;
  steps_ = 0;
  observe();
  return obs_;
}

StepResult Env::step(std::span<const double> action) {
  if (!walk_) throw std::logic_error("env: step before reset");
  if (action.size() != action_size()) throw std::invalid_argument("env: the action has the wrong size");
  StepResult result;
  double rate_sq = 0.0;
  std::vector<double> a(action.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    a[i] = clip1(action[i]);
    rate_sq += (a[i] - action_prev_[i]) * (a[i] - action_prev_[i]);
    action_state_[i] += config_.action_smoothing * (a[i] - action_state_[i]);
  }
  action_prev_ = a;
  input_ = to_cpg_input(action_state_);
  walk_->set_input(input_);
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
  result.thesis_reward = w.vx * vx + w.dt * config_.sample_s / config_.episode_s - w.y * dy * dy - w.z * dz * dz - w.pitch * pitch * pitch;
  result.reward = result.thesis_reward - config_.shaping.action_rate * rate_sq -
                  config_.shaping.joint_rate * joint_rate_sq / static_cast<double>(robot::kNumJoints) -
                  config_.shaping.few_feet * static_cast<double>(few_feet_ticks) / std::max(1, ticks);
  result.terminal = walk_->done_reason().has_value();
  result.done = walk_->ended() || steps_ >= config_.steps;
  observe();
  return result;
}

void Env::observe() {
  const plant::SensorReadings& r = walk_->reading();
  const walk::DoneCriteria& d = config_.walk.done;
  std::size_t k = 0;
  obs_[k++] = clip1((r.position_m.x() - start_m_.x()) / kPositionX_m);
  obs_[k++] = clip1((r.position_m.y() - start_m_.y()) / d.max_lateral_m);
  obs_[k++] = clip1((r.position_m.z() - start_m_.z()) / kPositionZ_m);
  for (int i = 0; i < 3; ++i) obs_[k++] = clip1(r.velocity_mps[i] / kVelocity_mps);
  for (double t : r.tau_Nm) obs_[k++] = clip1(t / robot::kServoTorqueLimit_Nm);
  obs_[k++] = clip1(r.rpy_rad.x() / d.max_abs_roll_rad);
  obs_[k++] = clip1(r.rpy_rad.y() / d.max_abs_pitch_rad);
  obs_[k++] = clip1(r.rpy_rad.z() / d.max_abs_yaw_rad);
  for (int i = 0; i < 3; ++i) obs_[k++] = clip1(r.angular_rate_rad_s[i] / kRate_rad_s);
  for (bool c : r.foot_contact) obs_[k++] = c ? 1.0 : -1.0;
  for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
    const robot::JointRange range = robot::joint_range(static_cast<robot::Joint>(j % robot::kJointsPerLeg));
    obs_[k++] = clip1((r.q_rad[j] - range.mid_rad()) / (0.5 * range.span_rad()));
  }
  for (double qd : r.qd_rad_s) obs_[k++] = clip1(qd / kJointRate_rad_s);
  for (double a : action_prev_) obs_[k++] = a;
}

walk::WalkResult Env::finish() {
  if (!walk_) throw std::logic_error("env: finish before reset");
  walk::WalkResult r = walk_->finish();
  walk_.reset();
  return r;
}

}  // namespace boogie::env
