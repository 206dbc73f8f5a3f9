#include "walk_telemetry.hpp"

#include <cmath>
#include <limits>

#include "boogie_lcm/bus_stats_t.hpp"
#include "boogie_lcm/commands_t.hpp"
#include "boogie_lcm/cpg_state_t.hpp"
#include "boogie_lcm/host_command_t.hpp"
#include "boogie_lcm/joint_states_t.hpp"
#include "boogie_lcm/policy_action_t.hpp"
#include "boogie_lcm/reward_terms_t.hpp"
#include "boogie_lcm/trunk_state_t.hpp"
#include "boogie_lcm/world_t.hpp"

namespace boogie::cli {

namespace {

std::int64_t to_utime(double t_s) { return std::llround(t_s * 1e6); }

boogie_lcm::reward_terms_t reward_message(double t_s, const env::RewardTerms& terms, double reward) {
  boogie_lcm::reward_terms_t m{};
  m.utime = to_utime(t_s);
  m.forward = terms.forward;
  m.alive = terms.alive;
  m.lateral = terms.lateral;
  m.height = terms.height;
  m.pitch = terms.pitch;
  m.thesis_reward = terms.sum();
  m.reward = reward;
  m.shaping = reward - m.thesis_reward;
  return m;
}

}  // namespace

WalkTelemetry::WalkTelemetry(std::vector<telemetry::Publisher*> sinks, Reward reward) : sinks_(std::move(sinks)), reward_(reward) {}

void WalkTelemetry::world(const plant::PlantConfig& plant) {
  boogie_lcm::world_t m{};
  m.utime = 0;
  m.terrain = plant::terrain_spec(plant.terrain);
  m.terrain_seed = static_cast<std::int64_t>(plant.terrain.seed);
  m.gravity_mps2 = plant.gravity_mps2;
  publish(telemetry::kWorldChannel, m, 0);
}

void WalkTelemetry::sample(const walk::WalkSample& s) {
  const std::int64_t utime = to_utime(s.t_s);
  boogie_lcm::trunk_state_t trunk{};
  trunk.utime = utime;
  for (std::size_t k = 0; k < 3; ++k) {
    trunk.position_m[k] = s.position_m[k];
    trunk.rpy_rad[k] = s.rpy_rad[k];
  }
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) trunk.contact[leg] = s.contact[leg] ? 1 : 0;
  publish(telemetry::kTrunkChannel, trunk, utime);

  boogie_lcm::joint_states_t joints{};
  boogie_lcm::commands_t commands{};
  joints.utime = commands.utime = utime;
  for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
    joints.q_rad[j] = s.q_rad[j];
    joints.q_ref_rad[j] = s.q_ref_rad[j];
    commands.tau_Nm[j] = s.tau_Nm[j];
  }
  publish(telemetry::kJointsChannel, joints, utime);
  publish(telemetry::kCommandsChannel, commands, utime);

  if (s.control) control(s.t_s, *s.control);
  if (s.command) host(utime, *s.command, s.control ? &*s.control : nullptr, s.waypoint);

  if (reward_ != Reward::kFromTrace) return;
  // Eq. 4.1 over each 50 ms of the trace, as the training environment works it out (v_x over the
  // step; y, z against the start: the first traced tick, a tick after the start).
  if (!start_) start_ = step_start_ = Mark{s.t_s, s.position_m};
  if (s.t_s - step_start_->t_s < env_.sample_s - 1e-9) return;
  const double vx = (s.position_m[0] - step_start_->position_m[0]) / (s.t_s - step_start_->t_s);
  const env::RewardTerms terms = env::thesis_reward_terms(env_.reward, env_.sample_s, env_.episode_s, vx, s.position_m[1] - start_->position_m[1],
                                                          s.position_m[2] - start_->position_m[2], s.rpy_rad[1]);
  // The shaping needs the training environment: NaN, and so is the training reward.
  publish(telemetry::kRewardChannel, reward_message(s.t_s, terms, std::numeric_limits<double>::quiet_NaN()), utime);
  step_start_ = Mark{s.t_s, s.position_m};
}

void WalkTelemetry::control(double t_s, const fw::ControlState& c) {
  if (!c.cpg) return;
  const std::int64_t utime = to_utime(t_s);
  boogie_lcm::cpg_state_t cpg{};
  cpg.utime = utime;
  for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
    cpg.x[j] = c.x[j];
    cpg.y[j] = c.y[j];
  }
  cpg.mu = c.input.mu;
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) cpg.theta_hk_rad[leg] = c.input.theta_hk_rad[leg];
  cpg.duty_factor = c.duty_factor;
  publish(telemetry::kCpgChannel, cpg, utime);
  if (c.actions_done == actions_published_ || c.action_size == 0) return;
  actions_published_ = c.actions_done;  // an action took effect since the last sample
  policy_action(t_s, std::span<const double>(c.action.data(), c.action_size), c.input);
}

void WalkTelemetry::host(std::int64_t utime, const host::HostCommand& c, const fw::ControlState* firmware,
                         const std::optional<std::pair<double, double>>& waypoint) {
  const bool changed = !last_host_ || last_host_->action != c.action || last_host_->gait != c.gait || last_host_->vx_mps != c.vx_mps ||
                       last_host_->wz_rad_s != c.wz_rad_s || waypoint != last_waypoint_;
  if (!changed && utime - last_host_utime_ < kHostPeriod_us) return;
  last_host_ = c;
  last_waypoint_ = waypoint;
  last_host_utime_ = utime;
  boogie_lcm::host_command_t m{};
  m.utime = utime;
  m.action = host::action_name(c.action);
  m.gait = std::string(core::gait_name(c.gait));
  m.vx_mps = c.vx_mps;
  m.wz_rad_s = c.wz_rad_s;
  const double unknown = std::numeric_limits<double>::quiet_NaN();
  m.mode = firmware != nullptr ? core::robot_mode_name(firmware->mode) : "";
  m.held_vx_mps = firmware != nullptr ? firmware->command.vx_mps : unknown;
  m.held_wz_rad_s = firmware != nullptr ? firmware->command.wz_rad_s : unknown;
  m.seeking = waypoint.has_value() ? 1 : 0;
  m.waypoint_m[0] = waypoint ? waypoint->first : unknown;
  m.waypoint_m[1] = waypoint ? waypoint->second : unknown;
  publish(telemetry::kHostChannel, m, utime);
}

void WalkTelemetry::policy_action(double t_s, std::span<const double> a, const core::CpgInput<double>& input) {
  boogie_lcm::policy_action_t action{};
  action.utime = to_utime(t_s);
  action.n = static_cast<std::int32_t>(a.size());
  action.action.assign(a.begin(), a.end());
  action.mu = input.mu;
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) action.theta_hk_rad[leg] = input.theta_hk_rad[leg];
  publish(telemetry::kPolicyChannel, action, action.utime);
}

void WalkTelemetry::commands(double t_s, const core::TickOutput<double>& out) {
  const std::int64_t utime = to_utime(t_s);
  boogie_lcm::joint_states_t joints{};
  boogie_lcm::commands_t commands{};
  joints.utime = commands.utime = utime;
  for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
    joints.q_rad[j] = std::numeric_limits<double>::quiet_NaN();
    joints.q_ref_rad[j] = out.q_ref_rad[j];
    commands.tau_Nm[j] = out.tau_Nm[j];
  }
  publish(telemetry::kJointsChannel, joints, utime);
  publish(telemetry::kCommandsChannel, commands, utime);
}

void WalkTelemetry::step(double t_s, const env::StepResult& r) {
  publish(telemetry::kRewardChannel, reward_message(t_s, r.terms, r.reward), to_utime(t_s));
}

void WalkTelemetry::finish(const walk::WalkResult& result) {
  if (!result.summary.bus) return;
  const walk::BusReport& bus = *result.summary.bus;
  const std::int64_t end = to_utime(result.summary.sim_time_s);
  for (const walk::BusReport::Bus& b : bus.buses) {
    boogie_lcm::bus_stats_t stats{};
    stats.utime = end;
    stats.bus = b.name;
    stats.frames = static_cast<std::int64_t>(b.frames);
    stats.load = b.load;
    // E2E figures are the servos' (commands), for every bus together: the per-bus split is not kept.
    stats.crc_errors = bus.command_e2e.crc_errors;
    stats.lost = bus.command_e2e.lost;
    stats.deadline_misses = bus.deadline_misses;
    publish(telemetry::kBusChannel, stats, end);
  }
}

}  // namespace boogie::cli
