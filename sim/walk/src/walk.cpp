#include "boogie/walk/walk.hpp"

#include <chrono>
#include <cmath>

#include "links.hpp"

namespace boogie::walk {

namespace {

constexpr double kPi = robot::kPi;

}  // namespace

std::optional<std::string> check_done(const DoneCriteria& c, const plant::PlantState& s, double ground_height_m) {
  const double h = s.position_m.z() - ground_height_m;
  if (c.non_foot_contact && s.non_foot_contact) return std::string("non_foot_contact");
  if (h < c.min_cg_height_m) return std::string("cg_below_min");
  if (h > c.max_cg_height_m) return std::string("cg_above_max");
  if (std::abs(s.rpy_rad.x()) > c.max_abs_roll_rad) return std::string("roll");
  if (std::abs(s.rpy_rad.y()) > c.max_abs_pitch_rad) return std::string("pitch");
  if (std::abs(s.rpy_rad.z()) > c.max_abs_yaw_rad) return std::string("yaw");
  if (std::abs(s.position_m.y()) > c.max_lateral_m) return std::string("lateral");
  return std::nullopt;
}

fw::ControlSpec control_spec(const WalkSpec& spec) { return {spec.controller, spec.control, spec.gait, spec.mu, spec.theta_hk_rad}; }

double gait_cycle_s(const WalkSpec& spec) {
  if (spec.controller == ControllerKind::kValidation) return 2.0;  // sin(πt)
  const double swing_s = kPi / spec.control.cpg.omega_swing_rad_s;
  return swing_s / (1.0 - core::gait_pattern(spec.gait).duty_factor);
}

WalkResult run_walk(const WalkSpec& spec, const std::function<void(double)>& progress) {
  plant::PlantConfig plant_config = spec.plant;
  plant_config.step_s = 1.0 / (spec.control.rate_hz * spec.substeps);
  plant::Plant plant(plant_config);
  std::unique_ptr<Link> link = make_link(spec);
  plant.reset(link->initial_targets());

  WalkResult result;
  WalkSummary& sum = result.summary;
  const auto ticks = static_cast<long>(std::llround(spec.duration_s * spec.control.rate_hz));
  const long trace_every =
      std::max(1L, static_cast<long>((static_cast<std::size_t>(ticks) + spec.max_trace_samples - 1) / std::max<std::size_t>(1, spec.max_trace_samples)));
  result.trace.reserve(static_cast<std::size_t>(ticks / trace_every + 1));
  const auto wall_start = std::chrono::steady_clock::now();

  const plant::PlantState& s = plant.state();
  const Eigen::Vector3d start = s.position_m;
  double yaw_prev = s.rpy_rad.z();
  double yaw_unwrapped = 0.0;
  std::array<long, robot::kNumLegs> contact_ticks{};         // after settle_s
  std::array<long, robot::kNumLegs> contact_ticks_cycles{};  // in the whole-cycle window
  long judged_ticks = 0;
  double rate_sq = 0.0;
  sum.cg_height_min_m = 1e9;
  sum.cg_height_max_m = -1e9;
  sum.stance_legs_min = static_cast<int>(robot::kNumLegs);
  const long settle_ticks = std::lround(spec.settle_s * spec.control.rate_hz);
  // The duty factors count the last whole cycles before the planned end.
  const long cycle_ticks = std::max(1L, std::lround(gait_cycle_s(spec) * spec.control.rate_hz));
  const long whole_cycles = (ticks - settle_ticks) / cycle_ticks;
  const long duty_from_tick = whole_cycles >= 1 ? ticks - whole_cycles * cycle_ticks : settle_ticks;
  long duty_ticks = 0;
  const long progress_every = std::max(1L, std::lround(spec.control.rate_hz));

  plant::Sensors sensor_model(spec.sensors);
  long n = 0;
  for (; n < ticks; ++n) {
    const plant::SensorReadings reading = sensor_model.read(s);
    const plant::JointArray& tau = link->exchange(static_cast<std::uint32_t>(n), reading);
    for (int k = 0; k < spec.substeps; ++k) plant.step(tau);

    if ((n + 1) % trace_every == 0) {
      const double t = static_cast<double>(n + 1) / spec.control.rate_hz;
      result.trace.push_back({t, {s.position_m.x(), s.position_m.y(), s.position_m.z()}, {s.rpy_rad.x(), s.rpy_rad.y(), s.rpy_rad.z()},
                              s.q_rad, link->targets(), s.tau_Nm, s.foot_contact});
    }

    const double dyaw = std::remainder(s.rpy_rad.z() - yaw_prev, 2.0 * kPi);
    yaw_unwrapped += dyaw;
    yaw_prev = s.rpy_rad.z();
    for (double t : s.tau_Nm) sum.max_abs_torque_Nm = std::max(sum.max_abs_torque_Nm, std::abs(t));
    sum.max_abs_roll_rad = std::max(sum.max_abs_roll_rad, std::abs(s.rpy_rad.x()));
    sum.max_abs_pitch_rad = std::max(sum.max_abs_pitch_rad, std::abs(s.rpy_rad.y()));
    sum.max_penetration_m = std::max(sum.max_penetration_m, s.max_penetration_m);
    if (n >= settle_ticks) {
      ++judged_ticks;
      const double h = s.position_m.z() - plant.ground_height_m(s.position_m.x(), s.position_m.y());
      sum.cg_height_min_m = std::min(sum.cg_height_min_m, h);
      sum.cg_height_max_m = std::max(sum.cg_height_max_m, h);
      int stance = 0;
      for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
        stance += s.foot_contact[leg] ? 1 : 0;
        contact_ticks[leg] += s.foot_contact[leg] ? 1 : 0;
        if (n >= duty_from_tick) contact_ticks_cycles[leg] += s.foot_contact[leg] ? 1 : 0;
      }
      if (n >= duty_from_tick) ++duty_ticks;
      sum.stance_legs_min = std::min(sum.stance_legs_min, stance);
      for (double qd : s.qd_rad_s) rate_sq += qd * qd;
    }
    const auto done = check_done(spec.done, s, plant.ground_height_m(s.position_m.x(), s.position_m.y()));
    if (done) {
      sum.done_reason = done;
      sum.fell = *done == "non_foot_contact" || *done == "cg_below_min" || *done == "roll" || *done == "pitch";
      ++n;
      break;
    }
    if (progress && (n + 1) % progress_every == 0) progress(static_cast<double>(n + 1) / static_cast<double>(ticks));
  }

  link->report(sum);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  sum.sim_time_s = static_cast<double>(n) / spec.control.rate_hz;
  sum.wall_time_s = wall;
  sum.real_time_factor = wall > 0.0 ? sum.sim_time_s / wall : 0.0;
  const Eigen::Vector3d d = s.position_m - start;
  sum.distance_m = std::hypot(d.x(), d.y());
  sum.mean_forward_velocity_mps = sum.sim_time_s > 0.0 ? d.x() / sum.sim_time_s : 0.0;
  sum.lateral_drift_m = d.y();
  sum.heading_change_rad = yaw_unwrapped;
  const bool whole_window = n == ticks && duty_ticks > 0;
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    const long loaded = whole_window ? contact_ticks_cycles[leg] : contact_ticks[leg];
    const long of = whole_window ? duty_ticks : judged_ticks;
    sum.duty_factor[leg] = of > 0 ? static_cast<double>(loaded) / static_cast<double>(of) : 0.0;
  }
  if (judged_ticks == 0) {
    sum.cg_height_min_m = sum.cg_height_max_m = s.position_m.z();
    sum.stance_legs_min = 0;
  }
  sum.joint_rate_rms_rad_s =
      judged_ticks > 0 ? std::sqrt(rate_sq / (static_cast<double>(judged_ticks) * robot::kNumJoints)) : 0.0;
  return result;
}

}  // namespace boogie::walk
