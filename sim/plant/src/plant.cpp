// The plant's half that no engine owns (plant.hpp): the servo model (the ±10 N·m clamp, latency,
// deadband, torque-speed line, backlash), the pushes' timing, the initial pose on the terrain and
// every quantity the sensors derive from an engine's raw state. The engines: engine.hpp.
#include "boogie/plant/plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "boogie/common/kinematics.hpp"
#include "engine.hpp"

namespace boogie::plant {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using robot::kNumJoints;
using robot::kNumLegs;

/// The lowest point of the feet above the ground for the trunk CG at `base` (level).
double lowest_foot_clearance(const Terrain& terrain, const JointArray& q, const Vector3d& base) {
  double clearance = 1e9;
  for (std::size_t leg = 0; leg < kNumLegs; ++leg) {
    const std::size_t i0 = leg * 3;
    const auto pts = kinematics::leg_points<double>(leg, q[i0], q[i0 + 1], q[i0 + 2]);
    const auto f = kinematics::leg_to_body(leg, pts.foot);
    const Vector3d foot = base + Vector3d(f.x, f.y, f.z);
    clearance = std::min(clearance, foot.z() - robot::kFootRadius_m - terrain.height(foot.x(), foot.y()));
  }
  return clearance;
}

}  // namespace

void ServoConfig::use_xm540(double volts) {
  const double f = std::clamp((volts - 11.1) / (14.8 - 11.1), 0.0, 1.0);
  stall_torque_Nm = 10.0 + f * (12.9 - 10.0);
  no_load_speed_rad_s = 2.93 + f * (3.87 - 2.93);
  backlash_rad = 0.25 * robot::kDegToRad;
}

bool parse_gravity(std::string_view text, double& gravity_mps2) {
  if (text == "earth") gravity_mps2 = robot::kEarthGravity_mps2;
  else if (text == "mars") gravity_mps2 = robot::kMarsGravity_mps2;
  else if (text == "moon") gravity_mps2 = robot::kMoonGravity_mps2;
  else {
    const std::string s(text);
    char* end = nullptr;
    const double g = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || !(g > 0.0 && g <= 100.0)) return false;
    gravity_mps2 = g;
  }
  return true;
}

TrunkBody trunk_body_of_mass(double mass_kg) {
  const double r = robot::kTrunkOuterRadius_m;
  const double h = robot::kTrunkHeight_m;
  return {mass_kg, mass_kg * (5.0 / 24.0 * r * r + h * h / 12.0), mass_kg * 5.0 / 12.0 * r * r};
}

TrunkBody trunk_body(const PlantConfig& config) {
  const double r = robot::kTrunkOuterRadius_m;
  const double area = 1.5 * std::sqrt(3.0) * r * r;
  return trunk_body_of_mass(config.mass_scale * robot::kAluminiumDensity_kg_m3 * area * robot::kTrunkHeight_m);
}

double robot_mass_kg(const PlantConfig& config) {
  const double segments_m = robot::kCoxaLength_m + robot::kFemurLength_m + robot::kTibiaLength_m;
  const double rs = robot::kSegmentRadius_m;
  return trunk_body(config).mass_kg + config.mass_scale * robot::kAluminiumDensity_kg_m3 * 6.0 * robot::kPi * rs * rs * segments_m;
}

bool parse_physics(std::string_view text, Physics& physics) {
  if (text == "ode") physics = Physics::kOde;
  else if (text == "mujoco") physics = Physics::kMujoco;
  else return false;
  return true;
}

const char* physics_name(Physics physics) { return physics == Physics::kMujoco ? "mujoco" : "ode"; }

struct Plant::Impl {
  PlantConfig config;
  Terrain terrain;
  std::unique_ptr<Engine> engine;
  std::vector<JointArray> delay;  ///< ServoConfig::latency_s: the commands in flight, oldest at delay_next
  std::size_t delay_next = 0;
  JointArray gap_rad{};           ///< ServoConfig::backlash_rad: each motor's place in its gap
  PlantState state;
  EngineState raw;
  Vector3d last_velocity = Vector3d::Zero();

  explicit Impl(const PlantConfig& c) : config(c), terrain(c.terrain) {
    if (!(config.servo.latency_s >= 0.0 && config.servo.latency_s <= ServoConfig::kMaxLatency_s)) {
      throw std::invalid_argument("plant: servo latency must be in [0, 0.05] s");
    }
    delay.assign(static_cast<std::size_t>(std::lround(config.servo.latency_s / config.step_s)), JointArray{});
    engine = config.physics == Physics::kMujoco ? make_mujoco_engine(config, terrain) : make_ode_engine(config, terrain);
  }

  void reset(const JointArray& q) {
    // Start high, then lower to touch: one exact shift on flat ground, a few on terrain.
    Vector3d base(0, 0, 0.5 + terrain.height(0, 0));
    for (int k = 0; k < 8; ++k) base.z() -= lowest_foot_clearance(terrain, q, base);
    engine->place(q, base);
    state = PlantState{};
    std::fill(delay.begin(), delay.end(), JointArray{});
    delay_next = 0;
    gap_rad = JointArray{};
    last_velocity = Vector3d::Zero();
    read_state(JointArray{});
    state.t_s = 0.0;
  }

  void step(const JointArray& tau_cmd) {
    const double limit = robot::kServoTorqueLimit_Nm;
    JointArray cmd{};
    for (std::size_t i = 0; i < kNumJoints; ++i) cmd[i] = std::isfinite(tau_cmd[i]) ? std::clamp(tau_cmd[i], -limit, limit) : 0.0;
    if (!delay.empty()) {  // the command of latency_s ago reaches the joints; this one waits its turn
      std::swap(cmd, delay[delay_next]);
      delay_next = (delay_next + 1) % delay.size();
    }
    JointArray joint{};
    for (std::size_t i = 0; i < kNumJoints; ++i) {
      const double rate = state.qd_rad_s[i];  // the engine's, read after the last step
      const double tau = servo_torque(i, cmd[i], rate);
      state.tau_Nm[i] = tau;
      joint[i] = tau - config.servo.viscous_friction_Nms_per_rad * rate;
    }
    Vector3d push = Vector3d::Zero();
    for (const Push& p : config.pushes) {
      if (state.t_s >= p.t_s && state.t_s < p.t_s + p.duration_s) push += Vector3d(p.force_x_N, p.force_y_N, 0.0);
    }
    engine->step(joint, push);
    read_state(state.tau_Nm);
    state.t_s += config.step_s;
  }

  /// What servo i gives at joint rate `rate` for the command `cmd` (ServoConfig).
  double servo_torque(std::size_t i, double cmd, double rate) {
    const ServoConfig& s = config.servo;
    double tau = std::abs(cmd) < s.deadband_Nm ? 0.0 : cmd;
    const double stall = s.stall_torque_Nm * s.strength;
    const double w = rate / s.no_load_speed_rad_s;
    tau = std::clamp(tau, std::max(-stall, -stall * (1.0 + w)), std::min(stall, stall * (1.0 - w)));
    if (s.backlash_rad > 0.0 && tau != 0.0) {
      // The motor's place in the gap (−b/2 .. b/2): it must sit against the side it pushes.
      const double side = tau > 0.0 ? 0.5 * s.backlash_rad : -0.5 * s.backlash_rad;
      const double travel = s.no_load_speed_rad_s < ServoConfig::kNoCurve ? s.no_load_speed_rad_s * config.step_s : s.backlash_rad;
      if (gap_rad[i] != side) {
        gap_rad[i] = std::abs(side - gap_rad[i]) <= travel ? side : gap_rad[i] + (side > gap_rad[i] ? travel : -travel);
        if (gap_rad[i] != side) tau = 0.0;  // still crossing
      }
    }
    return tau;
  }

  void read_state(const JointArray& tau) {
    engine->read(raw);
    const Matrix3d r = raw.attitude.toRotationMatrix();
    state.position_m = raw.position_m;
    state.attitude = raw.attitude;
    state.rpy_rad = {std::atan2(r(2, 1), r(2, 2)), std::asin(std::clamp(-r(2, 0), -1.0, 1.0)), std::atan2(r(1, 0), r(0, 0))};
    state.velocity_mps = raw.velocity_mps;
    state.angular_rate_rad_s = r.transpose() * raw.angular_rate_world_rad_s;
    const Vector3d accel = (raw.velocity_mps - last_velocity) / config.step_s;
    state.specific_force_mps2 = r.transpose() * (accel - Vector3d(0, 0, -config.gravity_mps2));
    last_velocity = raw.velocity_mps;
    state.q_rad = raw.q_rad;
    state.qd_rad_s = raw.qd_rad_s;
    state.tau_Nm = tau;
    state.foot_force_N = raw.foot_force_N;
    for (std::size_t leg = 0; leg < kNumLegs; ++leg) state.foot_contact[leg] = state.foot_force_N[leg] > 0.05;
    state.trunk_contact = raw.trunk_contact;
    state.leg_contact = raw.leg_contact;
    state.max_penetration_m = raw.max_penetration_m;
  }
};

Plant::Plant(const PlantConfig& config) : impl_(std::make_unique<Impl>(config)) {}
Plant::~Plant() = default;
void Plant::reset(const JointArray& q_rad) { impl_->reset(q_rad); }
void Plant::step(const JointArray& tau_cmd_Nm) { impl_->step(tau_cmd_Nm); }
const PlantState& Plant::state() const { return impl_->state; }
const PlantConfig& Plant::config() const { return impl_->config; }
double Plant::ground_height_m(double x_m, double y_m) const { return impl_->terrain.height(x_m, y_m); }
double Plant::total_mass_kg() const { return impl_->engine->total_mass_kg(); }
double Plant::trunk_mass_kg() const { return impl_->engine->trunk_mass_kg(); }
Eigen::Matrix3d Plant::trunk_inertia_kgm2() const { return impl_->engine->trunk_inertia_kgm2(); }

}  // namespace boogie::plant
