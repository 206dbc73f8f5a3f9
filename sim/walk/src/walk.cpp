#include "boogie/walk/walk.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "links.hpp"

namespace boogie::walk {

namespace {

constexpr double kPi = robot::kPi;

}  // namespace

std::optional<std::string> check_done(const DoneCriteria& c, const plant::PlantState& s, double ground_height_m) {
  const double h = s.position_m.z() - ground_height_m;
  if (c.trunk_contact && s.trunk_contact) return std::string("trunk_contact");
  if (c.leg_contact && s.leg_contact) return std::string("leg_contact");
  if (h < c.min_cg_height_m) return std::string("cg_below_min");
  if (h > c.max_cg_height_m) return std::string("cg_above_max");
  if (std::abs(s.rpy_rad.x()) > c.max_abs_roll_rad) return std::string("roll");
  if (std::abs(s.rpy_rad.y()) > c.max_abs_pitch_rad) return std::string("pitch");
  if (std::abs(s.rpy_rad.z()) > c.max_abs_yaw_rad) return std::string("yaw");
  if (std::abs(s.position_m.y()) > c.max_lateral_m) return std::string("lateral");
  return std::nullopt;
}

std::optional<double> command_progress(const WalkSummary& s) {
  double x = 0.0, y = 0.0, yaw = 0.0;
  constexpr double kStep_s = 1e-3;
  for (const CommandTracking& t : s.command_tracking) {
    const long steps = std::lround(std::max(0.0, t.t_end_s - t.t_start_s) / kStep_s);
    for (long k = 0; k < steps; ++k) {
      x += t.vx_command_mps * std::cos(yaw) * kStep_s;
      y += t.vx_command_mps * std::sin(yaw) * kStep_s;
      yaw += t.wz_command_rad_s * kStep_s;
    }
  }
  const double length = std::hypot(x, y);
  if (length < 0.05) return std::nullopt;
  const double dx = s.mean_forward_velocity_mps * s.sim_time_s;  // the walk's Δx
  const double dy = s.lateral_drift_m;
  return (dx * x + dy * y) / (length * length);
}

double gait_cycle_s(const WalkSpec& spec) {
  if (spec.controller == ControllerKind::kValidation) return 2.0;  // sin(πt)
  const double swing_s = kPi / spec.control.cpg.omega_swing_rad_s;
  return swing_s / (1.0 - core::gait_pattern(spec.gait).duty_factor);
}

struct Walk::Impl {
  explicit Impl(const WalkSpec& s)
      : spec(starting_as_commanded(s)), plant(plant_config(s)), link(make_link(spec)), sensor_model(s.sensors), st(plant.state()) {
    if (spec.host) {
      driver.emplace(*spec.host);
      commanded();
      cycle_ticks_tracking = std::max(1L, std::lround(gait_cycle_s(spec) * spec.control.rate_hz));
      for (const host::Segment& seg : spec.host->script) {
        CommandTracking t;
        t.t_start_s = seg.t_s;
        t.mode = host::action_name(seg.command.action);
        const bool walks = seg.command.action == host::Action::kWalk;  // any other row asks the robot to stay
        t.vx_command_mps = walks ? seg.command.vx_mps : 0.0;
        t.wz_command_rad_s = walks ? seg.command.wz_rad_s : 0.0;
        tracking.push_back(t);
      }
      cycle_means.resize(tracking.size());
      if (spec.host->mission) {
        result.summary.mission.emplace();
        result.summary.mission->waypoints = *spec.host->mission;
      }
    }
    plant.reset(link->initial_targets());
    ticks = static_cast<long>(std::llround(spec.duration_s * spec.control.rate_hz));
    trace_every = spec.max_trace_samples == 0
                      ? 0
                      : std::max(1L, static_cast<long>((static_cast<std::size_t>(ticks) + spec.max_trace_samples - 1) / spec.max_trace_samples));
    if (trace_every > 0) result.trace.reserve(static_cast<std::size_t>(ticks / trace_every + 1));
    wall_start = std::chrono::steady_clock::now();
    start = st.position_m;
    yaw_prev = st.rpy_rad.z();
    result.summary.cg_height_min_m = 1e9;
    result.summary.cg_height_max_m = -1e9;
    result.summary.stance_legs_min = static_cast<int>(robot::kNumLegs);
    settle_ticks = std::lround(spec.settle_s * spec.control.rate_hz);
    // The duty factors count the last whole cycles before the planned end.
    const long cycle_ticks = std::max(1L, std::lround(gait_cycle_s(spec) * spec.control.rate_hz));
    whole_cycles = (ticks - settle_ticks) / cycle_ticks;
    duty_from_tick = whole_cycles >= 1 ? ticks - whole_cycles * cycle_ticks : settle_ticks;
    min_swing_ticks = std::max(1L, std::lround(kMinSwing_s * spec.control.rate_hz));
    reading = sensor_model.read(st);
  }

  /// With a host, the firmware starts as the host's first command asks (its start command: walking
  /// at it from the first tick, or standing), so that the robot is placed in that gait's pose and
  /// no start command of its own runs before the host's first frame. Measured: a walk that started
  /// at the tuned tripod's stride and then stood at the host's zero command yawed 6° in 0.2 s.
  static WalkSpec starting_as_commanded(const WalkSpec& s) {
    WalkSpec out = s;
    if (plant::is_heightfield(s.plant.terrain)) out.done.leg_contact = false;  // DoneCriteria::leg_contact
    if (!s.bus.firmware_in_process) return out;  // a firmware process starts as its own command line says
    if (!s.host || s.host->mission || s.host->script.empty()) {
      if (s.host) out.control.motion.start_vx_mps = out.control.motion.start_wz_rad_s = 0.0;  // a mission starts standing
      return out;
    }
    const host::HostCommand& first = s.host->script.front().command;
    const bool walks = first.action == host::Action::kWalk;
    core::MotionConfig& m = out.control.motion;
    m.start_vx_mps = walks ? std::clamp(first.vx_mps, m.vx_min_mps, m.vx_max_mps) : 0.0;
    m.start_wz_rad_s = walks ? std::clamp(first.wz_rad_s, -m.wz_max_rad_s, m.wz_max_rad_s) : 0.0;
    return out;
  }

  static plant::PlantConfig plant_config(const WalkSpec& s) {
    plant::PlantConfig c = s.plant;
    c.step_s = 1.0 / (s.control.rate_hz * s.substeps);
    return c;
  }

  /// A commanded walk turns and drifts by design: the yaw and lateral isdone criteria are off.
  void commanded() {
    spec.done.max_abs_yaw_rad = std::numeric_limits<double>::infinity();
    spec.done.max_lateral_m = std::numeric_limits<double>::infinity();
  }

  /// The host's command for the tick about to run, given to the link once (the firmware's view
  /// may send the tick's frames ahead of tick()).
  void command_host() {
    if (!driver || commanded_tick == n) return;
    commanded_tick = n;
    command = driver->at(static_cast<double>(n) / spec.control.rate_hz, pose());
    link->set_host_command(*command);
  }

  bool tick() {
    if (ended) return false;
    WalkSummary& sum = result.summary;
    command_host();
    const Eigen::Vector3d before = st.position_m;
    const plant::JointArray& tau = link->exchange(static_cast<std::uint32_t>(n), reading);
    for (int k = 0; k < spec.substeps; ++k) plant.step(tau);
    reading = sensor_model.read(st);

    if (trace_every > 0 && (n + 1) % trace_every == 0) {
      const double t = static_cast<double>(n + 1) / spec.control.rate_hz;
      result.trace.push_back({t, {st.position_m.x(), st.position_m.y(), st.position_m.z()}, {st.rpy_rad.x(), st.rpy_rad.y(), st.rpy_rad.z()},
                              st.q_rad, link->targets(), st.tau_Nm, st.foot_contact, link->control(), command, sought_waypoint()});
      if (sample_hook) sample_hook(result.trace.back());
    }

    const double dyaw = std::remainder(st.rpy_rad.z() - yaw_prev, 2.0 * kPi);
    yaw_unwrapped += dyaw;
    yaw_prev = st.rpy_rad.z();
    if (driver) track(st.position_m - before, dyaw);
    sum.max_distance_from_start_m = std::max(sum.max_distance_from_start_m, std::hypot(st.position_m.x() - start.x(), st.position_m.y() - start.y()));
    for (double t : st.tau_Nm) sum.max_abs_torque_Nm = std::max(sum.max_abs_torque_Nm, std::abs(t));
    sum.max_abs_roll_rad = std::max(sum.max_abs_roll_rad, std::abs(st.rpy_rad.x()));
    sum.max_abs_pitch_rad = std::max(sum.max_abs_pitch_rad, std::abs(st.rpy_rad.y()));
    sum.max_penetration_m = std::max(sum.max_penetration_m, st.max_penetration_m);
    if (st.leg_contact) sum.leg_contact_s += 1.0 / spec.control.rate_hz;
    const double ground = plant.ground_height_m(st.position_m.x(), st.position_m.y());
    if (n >= settle_ticks) {
      ++judged_ticks;
      const double h = st.position_m.z() - ground;
      sum.cg_height_min_m = std::min(sum.cg_height_min_m, h);
      sum.cg_height_max_m = std::max(sum.cg_height_max_m, h);
      int stance = 0;
      for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
        stance += st.foot_contact[leg] ? 1 : 0;
        contact_ticks[leg] += st.foot_contact[leg] ? 1 : 0;
        if (n >= duty_from_tick) contact_ticks_cycles[leg] += st.foot_contact[leg] ? 1 : 0;
      }
      if (n >= duty_from_tick) ++duty_ticks;
      sum.stance_legs_min = std::min(sum.stance_legs_min, stance);
      stance_3plus_ticks += stance >= 3 ? 1 : 0;
      for (double qd : st.qd_rad_s) rate_sq += qd * qd;
      if (n == settle_ticks) judged_from = st.position_m;
      // Mechanical power at the joints, each |τ·q̇| (a servo spends energy braking too).
      for (std::size_t j = 0; j < robot::kNumJoints; ++j) energy_J += std::abs(st.tau_Nm[j] * st.qd_rad_s[j]) / spec.control.rate_hz;
    }
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      const bool down = st.foot_contact[leg];
      if (down && !was_down[leg] && n >= settle_ticks) {  // contact regained: a step after a swing, or chatter
        const bool step = off_ticks[leg] >= min_swing_ticks;
        ++(step ? sum.touchdowns : sum.contact_chatter)[leg];
        if (step && n >= duty_from_tick) ++window_touchdowns[leg];
      }
      off_ticks[leg] = down ? 0 : off_ticks[leg] + 1;
    }
    was_down = st.foot_contact;
    ++n;
    if (!driver && link->host_heard()) commanded();  // a host in another process (`boogie host`)
    const auto done = check_done(spec.done, st, ground);
    if (done) {
      sum.done_reason = done;
      sum.fell = *done == "trunk_contact" || *done == "leg_contact" || *done == "cg_below_min" || *done == "roll" || *done == "pitch";
      ended = true;
    }
    if (n >= ticks) ended = true;
    return !ended;
  }

  /// The energy figures over the judged ticks (after settle_s): Σ|τ·q̇|·dt, its mean power, and
  /// the cost of transport E / (m·g·d) over the CG's planar displacement d in that time (none
  /// below 1 cm/s: turning on the spot or standing has no transport to divide by).
  void report_energy(WalkSummary& sum) const {
    sum.mechanical_energy_J = energy_J;
    const double judged_s = static_cast<double>(judged_ticks) / spec.control.rate_hz;
    sum.mean_mechanical_power_W = judged_s > 0.0 ? energy_J / judged_s : 0.0;
    const double d = std::hypot(st.position_m.x() - judged_from.x(), st.position_m.y() - judged_from.y());
    if (judged_s > 0.0 && d / judged_s >= kMinTransportSpeed_mps) {
      sum.cost_of_transport = energy_J / (plant.total_mass_kg() * spec.plant.gravity_mps2 * d);
    }
  }

  /// The mission's waypoint being sought, if any.
  std::optional<std::pair<double, double>> sought_waypoint() const {
    const host::PathFollower* f = driver ? driver->follower() : nullptr;
    if (f == nullptr || f->done()) return std::nullopt;
    return f->waypoints()[f->reached()];
  }

  /// The CG in the plane from where it started, and the heading: what the host's follower reads.
  host::Pose2 pose() const { return {st.position_m.x() - start.x(), st.position_m.y() - start.y(), yaw_unwrapped}; }

  /// A tick's motion against the command: per CPG cycle of the segment, after its settling.
  void track(const Eigen::Vector3d& moved, double dyaw) {
    const double rate = spec.control.rate_hz;
    const double t = static_cast<double>(n) / rate;  // the tick's start
    if (result.summary.mission) {
      const double e = driver->follower()->path_error_m(pose());
      path_error_sq += e * e;
      ++path_ticks;
      result.summary.mission->path_error_max_m = std::max(result.summary.mission->path_error_max_m, e);
    }
    if (tracking.empty()) return;
    while (segment + 1 < tracking.size() && tracking[segment + 1].t_start_s <= t + 1e-12) {
      ++segment;
      cycle_n = 0;
      cycle_vx = cycle_wz = 0.0;
    }
    if (t < tracking[segment].t_start_s + kTrackingSettle_s - 1e-12) return;
    const double vx = (moved.x() * std::cos(yaw_unwrapped) + moved.y() * std::sin(yaw_unwrapped)) * rate;
    cycle_vx += vx;
    cycle_wz += dyaw * rate;
    if (++cycle_n < cycle_ticks_tracking) return;
    cycle_means[segment].emplace_back(cycle_vx / static_cast<double>(cycle_n), cycle_wz / static_cast<double>(cycle_n));
    cycle_n = 0;
    cycle_vx = cycle_wz = 0.0;
  }

  void report_tracking(WalkSummary& sum) {
    for (std::size_t i = 0; i < tracking.size(); ++i) {
      CommandTracking& t = tracking[i];
      t.t_end_s = i + 1 < tracking.size() ? tracking[i + 1].t_start_s : sum.sim_time_s;
      const auto& m = cycle_means[i];
      t.cycles = static_cast<int>(m.size());
      if (m.empty()) continue;
      double ev = 0.0, ew = 0.0, sv = 0.0, sw = 0.0;
      for (const auto& [vx, wz] : m) {
        ev += (vx - t.vx_command_mps) * (vx - t.vx_command_mps);
        ew += (wz - t.wz_command_rad_s) * (wz - t.wz_command_rad_s);
        sv += vx;
        sw += wz;
      }
      const double k = static_cast<double>(m.size());
      t.vx_rms_error_mps = std::sqrt(ev / k);
      t.wz_rms_error_rad_s = std::sqrt(ew / k);
      t.vx_mean_mps = sv / k;
      t.wz_mean_rad_s = sw / k;
    }
    sum.command_tracking = tracking;
    if (sum.mission) {
      MissionReport& r = *sum.mission;
      r.reached = driver->follower()->reached() - 1;  // the follower counts the start as its first point
      r.all_reached = driver->follower()->done();
      r.path_error_rms_m = path_ticks > 0 ? std::sqrt(path_error_sq / static_cast<double>(path_ticks)) : 0.0;
      const auto [lx, ly] = r.waypoints.back();
      const host::Pose2 end = pose();
      r.end_error_m = std::hypot(end.x_m - lx, end.y_m - ly);
    }
  }

  WalkResult finish() {
    WalkSummary& sum = result.summary;
    link->report(sum);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    sum.sim_time_s = static_cast<double>(n) / spec.control.rate_hz;
    sum.physics = plant::physics_name(spec.plant.physics);
    sum.terrain = plant::terrain_spec(spec.plant.terrain);
    sum.terrain_seed = spec.plant.terrain.seed;
    sum.reflex = reflex_spec(spec.control.reflex);
    sum.wall_time_s = wall;
    sum.real_time_factor = wall > 0.0 ? sum.sim_time_s / wall : 0.0;
    const Eigen::Vector3d d = st.position_m - start;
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
      sum.cg_height_min_m = sum.cg_height_max_m = st.position_m.z();
      sum.stance_legs_min = 0;
    }
    sum.stance_3plus_fraction = judged_ticks > 0 ? static_cast<double>(stance_3plus_ticks) / static_cast<double>(judged_ticks) : 0.0;
    sum.gait_cycles = static_cast<double>(judged_ticks) / (gait_cycle_s(spec) * spec.control.rate_hz);
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      if (whole_window && whole_cycles >= 1) {
        sum.touchdowns_per_cycle[leg] = static_cast<double>(window_touchdowns[leg]) / static_cast<double>(whole_cycles);
      } else {
        sum.touchdowns_per_cycle[leg] = sum.gait_cycles > 0.0 ? sum.touchdowns[leg] / sum.gait_cycles : 0.0;
      }
    }
    sum.joint_rate_rms_rad_s =
        judged_ticks > 0 ? std::sqrt(rate_sq / (static_cast<double>(judged_ticks) * robot::kNumJoints)) : 0.0;
    report_energy(sum);
    if (driver) report_tracking(sum);
    return std::move(result);
  }

  WalkSpec spec;
  SampleHook sample_hook;
  plant::Plant plant;
  std::unique_ptr<Link> link;
  plant::Sensors sensor_model;
  const plant::PlantState& st;
  plant::SensorReadings reading;
  WalkResult result;
  long ticks = 0;
  long trace_every = 0;  // 0: no trace
  long n = 0;            // ticks done
  bool ended = false;
  std::chrono::steady_clock::time_point wall_start;
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  double yaw_prev = 0.0;
  double yaw_unwrapped = 0.0;
  std::array<long, robot::kNumLegs> contact_ticks{};         // after settle_s
  std::array<long, robot::kNumLegs> contact_ticks_cycles{};  // in the whole-cycle window
  std::array<bool, robot::kNumLegs> was_down{};  // the feet's contact at the previous tick
  std::array<long, robot::kNumLegs> off_ticks{};  // ticks each foot has been off the ground, up to the previous tick
  std::array<int, robot::kNumLegs> window_touchdowns{};  // in the whole-cycle window
  long min_swing_ticks = 1;
  long whole_cycles = 0;
  long stance_3plus_ticks = 0;                    // after settle_s
  long judged_ticks = 0;
  long settle_ticks = 0;
  long duty_from_tick = 0;
  long duty_ticks = 0;
  double rate_sq = 0.0;
  double energy_J = 0.0;                                      // Σ|τ·q̇|·dt over the judged ticks
  Eigen::Vector3d judged_from = Eigen::Vector3d::Zero();      // the CG at the first judged tick
  // The host (WalkSpec::host).
  std::optional<host::HostDriver> driver;
  std::optional<host::HostCommand> command;  // this tick's
  long commanded_tick = -1;
  std::vector<CommandTracking> tracking;
  std::vector<std::vector<std::pair<double, double>>> cycle_means;  // per segment: each cycle's mean vx, ωz
  std::size_t segment = 0;
  long cycle_ticks_tracking = 1;
  long cycle_n = 0;
  double cycle_vx = 0.0;
  double cycle_wz = 0.0;
  double path_error_sq = 0.0;
  long path_ticks = 0;
};

Walk::Walk(const WalkSpec& spec) : impl_(std::make_unique<Impl>(spec)) {}
Walk::~Walk() = default;
bool Walk::tick() { return impl_->tick(); }
void Walk::set_input(const core::CpgInput<double>& input) { impl_->link->set_input(input); }
long Walk::ticks_done() const { return impl_->n; }
bool Walk::ended() const { return impl_->ended; }
const plant::PlantState& Walk::state() const { return impl_->st; }
const plant::SensorReadings& Walk::reading() const { return impl_->reading; }
FirmwareView Walk::firmware_view() {
  impl_->command_host();
  return impl_->link->firmware_view(static_cast<std::uint32_t>(impl_->n), impl_->reading);
}
double Walk::ground_height_m() const { return impl_->plant.ground_height_m(impl_->st.position_m.x(), impl_->st.position_m.y()); }
const std::optional<std::string>& Walk::done_reason() const { return impl_->result.summary.done_reason; }
std::optional<fw::ControlState> Walk::control() const { return impl_->link->control(); }
void Walk::on_sample(SampleHook hook) { impl_->sample_hook = std::move(hook); }
void Walk::stop() {
  if (impl_->ended) return;
  impl_->ended = true;
  impl_->result.summary.done_reason = "interrupted";
}
WalkResult Walk::finish() { return impl_->finish(); }

WalkResult run_walk(const WalkSpec& spec, const std::function<void(double)>& progress, const SampleHook& on_sample,
                    const std::atomic<bool>* stop) {
  Walk walk(spec);
  walk.on_sample(on_sample);
  const long progress_every = std::max(1L, std::lround(spec.control.rate_hz));
  const auto ticks = static_cast<double>(std::llround(spec.duration_s * spec.control.rate_hz));
  while (walk.tick()) {
    if (progress && walk.ticks_done() % progress_every == 0) progress(static_cast<double>(walk.ticks_done()) / ticks);
    if (stop != nullptr && stop->load()) walk.stop();
  }
  return walk.finish();
}

std::string reflex_spec(const core::ReflexConfig& r) {
  if (!r.enabled()) return "off";
  std::string out;
  char b[48];
  const auto add = [&](const char* key, double v) {
    std::snprintf(b, sizeof b, "%s%s:%g", out.empty() ? "" : ",", key, v);
    out += b;
  };
  if (r.hold_above_rad > 0.0) add("hold", r.hold_above_rad / robot::kDegToRad);
  if (r.level_gain_per_s > 0.0) add("level", r.level_gain_per_s);
  if (r.level_nose_up) add("nose-up", 1.0);
  add("max", r.max_knee_rad / robot::kDegToRad);
  if (r.raise_lift_rad > 0.0) {
    add("lift", r.raise_lift_rad / robot::kDegToRad);
    add("early", r.early_above_rad / robot::kDegToRad);
  }
  return out;
}

}  // namespace boogie::walk
