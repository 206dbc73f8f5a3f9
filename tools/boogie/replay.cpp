#include "replay.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>

#include "boogie/common/kinematics.hpp"
#include "boogie/telemetry/lcm_decode.hpp"
#include "boogie/telemetry/lcm_log.hpp"
#include "boogie/telemetry/lcm_log_reader.hpp"
#include "boogie_lcm/commands_t.hpp"
#include "boogie_lcm/host_command_t.hpp"
#include "boogie_lcm/world_t.hpp"
#include "boogie_lcm/joint_states_t.hpp"
#include "boogie_lcm/trunk_state_t.hpp"

namespace boogie::cli {

namespace {

using Matrix3 = std::array<std::array<double, 3>, 3>;

/// R = Rz(yaw)·Ry(pitch)·Rx(roll), body to world.
Matrix3 rotation(const std::array<double, 3>& rpy_rad) {
  const double cr = std::cos(rpy_rad[0]), sr = std::sin(rpy_rad[0]);
  const double cp = std::cos(rpy_rad[1]), sp = std::sin(rpy_rad[1]);
  const double cy = std::cos(rpy_rad[2]), sy = std::sin(rpy_rad[2]);
  return {{{cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr},
           {sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr},
           {-sp, cp * sr, cp * cr}}};
}

/// The same rotation as a unit quaternion x, y, z, w.
std::array<double, 4> quaternion(const std::array<double, 3>& rpy_rad) {
  const double cr = std::cos(0.5 * rpy_rad[0]), sr = std::sin(0.5 * rpy_rad[0]);
  const double cp = std::cos(0.5 * rpy_rad[1]), sp = std::sin(0.5 * rpy_rad[1]);
  const double cy = std::cos(0.5 * rpy_rad[2]), sy = std::sin(0.5 * rpy_rad[2]);
  return {sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy};
}

Point3 to_world(const Point3& origin, const Matrix3& r, const kinematics::Vec3<double>& leg_point, std::size_t leg) {
  const kinematics::Vec3<double> b = kinematics::leg_to_body(leg, leg_point);
  Point3 w{};
  for (std::size_t i = 0; i < 3; ++i) w[i] = origin[i] + r[i][0] * b.x + r[i][1] * b.y + r[i][2] * b.z;
  return w;
}

/// A sample the page can draw: a `boogie fw` log, for one, has no measured joint angles (NaN).
bool drawable(const RunSample& s) {
  const auto finite = [](const auto& values) {
    return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
  };
  return std::isfinite(s.t_s) && finite(s.position_m) && finite(s.rpy_rad) && finite(s.q_rad);
}

/// Six decimals: a micrometre, a millionth of the torque limit; keeps the JSON small.
double rounded(double v) { return std::round(v * 1e6) / 1e6; }

template <std::size_t N>
nlohmann::json rounded(const std::array<double, N>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(rounded(x));
  return a;
}

}  // namespace

ReplayLeg leg_in_world(std::size_t leg, const Point3& position_m, const std::array<double, 3>& rpy_rad, double hip_rad,
                       double knee_rad, double ankle_rad) {
  const Matrix3 r = rotation(rpy_rad);
  const kinematics::LegPoints<double> p = kinematics::leg_points<double>(leg, hip_rad, knee_rad, ankle_rad);
  ReplayLeg out;
  out.hip_m = to_world(position_m, r, {0.0, 0.0, 0.0}, leg);
  out.knee_m = to_world(position_m, r, p.knee, leg);
  out.ankle_m = to_world(position_m, r, p.ankle, leg);
  out.foot_m = to_world(position_m, r, p.foot, leg);
  return out;
}

namespace {

/// The commanded path at each frame, and the mission's waypoints (Replay::commanded_m,
/// waypoints_m), from the samples that make them.
void commanded_path(std::span<const RunSample> samples, Replay& replay) {
  const auto first = std::find_if(samples.begin(), samples.end(), drawable);
  if (first == samples.end() || std::none_of(samples.begin(), samples.end(), [](const RunSample& s) { return s.command.has_value(); })) return;
  const Point3 start = first->position_m;
  double x = start[0];
  double y = start[1];
  double yaw = first->rpy_rad[2];
  std::size_t frame = 0;
  const RunSample* prev = nullptr;
  for (const RunSample& s : samples) {
    if (!drawable(s) || s.t_s < first->t_s) continue;
    if (prev != nullptr && prev->command) {  // the command in force from the last sample to this one
      const double dt = s.t_s - prev->t_s;
      const double vx = (*prev->command)[0];
      const double wz = (*prev->command)[1];
      x += vx * std::cos(yaw + 0.5 * wz * dt) * dt;
      y += vx * std::sin(yaw + 0.5 * wz * dt) * dt;
      yaw += wz * dt;
    }
    prev = &s;
    while (frame < replay.frames.size() && replay.frames[frame].t_s <= s.t_s) {
      replay.commanded_m.push_back({x, y, start[2]});
      ++frame;
    }
    if (s.waypoint_m) {
      const Point3 w{start[0] + (*s.waypoint_m)[0], start[1] + (*s.waypoint_m)[1], start[2]};
      if (replay.waypoints_m.empty() || replay.waypoints_m.back() != w) replay.waypoints_m.push_back(w);
    }
  }
}

}  // namespace

Replay make_replay(std::span<const RunSample> samples) {
  Replay replay;
  replay.samples = samples.size();
  // A nanosecond of slack, so that a 1 kHz trace keeps every 17th tick and not every 18th
  // through rounding of the time stamps.
  const double min_gap_s = 1.0 / kReplayMaxFramesPerSecond - 1e-9;
  for (const RunSample& s : samples) {
    if (!drawable(s)) continue;
    if (!replay.frames.empty() && s.t_s < replay.frames.back().t_s + min_gap_s) continue;
    ReplayFrame f;
    f.t_s = s.t_s;
    f.position_m = s.position_m;
    f.quaternion_xyzw = quaternion(s.rpy_rad);
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      const auto q = [&](robot::Joint j) { return s.q_rad[robot::joint_index(leg, j)]; };
      ReplayLeg l = leg_in_world(leg, s.position_m, s.rpy_rad, q(robot::Joint::kHip), q(robot::Joint::kKnee), q(robot::Joint::kAnkle));
      l.contact = s.contact[leg];
      for (std::size_t j = 0; j < robot::kJointsPerLeg; ++j) {
        const double tau = s.tau_Nm[leg * robot::kJointsPerLeg + j];
        l.torque_fraction[j] = std::isfinite(tau) ? std::min(std::abs(tau) / robot::kServoTorqueLimit_Nm, 1.0) : 1.0;
      }
      f.legs[leg] = l;
    }
    replay.frames.push_back(f);
  }
  commanded_path(samples, replay);
  return replay;
}

namespace {

nlohmann::json rounded_points(const std::vector<Point3>& points) {
  nlohmann::json a = nlohmann::json::array();
  for (const Point3& p : points) a.push_back(rounded(p));
  return a;
}

/// Heights to 0.1 mm: a 5 mm step's edge keeps its place, and 250,000 samples stay near 2 MB.
nlohmann::json terrain_json(const TerrainGrid& g) {
  nlohmann::json z = nlohmann::json::array();
  for (double h : g.z_m) z.push_back(std::round(h * 1e4) / 1e4);
  return {{"spec", g.spec}, {"origin_m", {g.x0_m, g.y0_m}}, {"step_m", g.step_m}, {"nx", g.nx}, {"ny", g.ny}, {"z_m", std::move(z)}};
}

}  // namespace

TerrainGrid terrain_grid(const plant::TerrainConfig& config, std::span<const ReplayFrame> frames, double margin_m) {
  TerrainGrid g;
  g.spec = plant::terrain_spec(config);
  if (frames.empty()) return g;
  double x_lo = frames.front().position_m[0], x_hi = x_lo, y_lo = frames.front().position_m[1], y_hi = y_lo;
  for (const ReplayFrame& f : frames) {
    x_lo = std::min(x_lo, f.position_m[0]);
    x_hi = std::max(x_hi, f.position_m[0]);
    y_lo = std::min(y_lo, f.position_m[1]);
    y_hi = std::max(y_hi, f.position_m[1]);
  }
  x_lo -= margin_m, x_hi += margin_m, y_lo -= margin_m, y_hi += margin_m;
  const double area = (x_hi - x_lo) * (y_hi - y_lo);
  g.step_m = std::max(0.01, std::sqrt(area / static_cast<double>(kMaxTerrainSamples)) * 1.01);
  g.nx = static_cast<std::size_t>(std::floor((x_hi - x_lo) / g.step_m)) + 1;
  g.ny = static_cast<std::size_t>(std::floor((y_hi - y_lo) / g.step_m)) + 1;
  g.x0_m = x_lo;
  g.y0_m = y_lo;
  const plant::Terrain terrain(config);
  g.z_m.reserve(g.nx * g.ny);
  for (std::size_t j = 0; j < g.ny; ++j) {
    for (std::size_t i = 0; i < g.nx; ++i) {
      g.z_m.push_back(terrain.height(g.x0_m + static_cast<double>(i) * g.step_m, g.y0_m + static_cast<double>(j) * g.step_m));
    }
  }
  return g;
}

nlohmann::json to_json(const Replay& replay) {
  nlohmann::json vertices = nlohmann::json::array();
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    const kinematics::Vec3<double> v = kinematics::leg_to_body(leg, {0.0, 0.0, 0.0});  // each hip sits on its vertex
    vertices.push_back(rounded(std::array<double, 3>{v.x, v.y, v.z}));
  }
  nlohmann::json frames = nlohmann::json::array();
  for (const ReplayFrame& f : replay.frames) {
    nlohmann::json legs = nlohmann::json::array();
    for (const ReplayLeg& l : f.legs) {
      legs.push_back({{"hip_m", rounded(l.hip_m)},
                      {"knee_m", rounded(l.knee_m)},
                      {"ankle_m", rounded(l.ankle_m)},
                      {"foot_m", rounded(l.foot_m)},
                      {"contact", l.contact},
                      {"torque_fraction", rounded(l.torque_fraction)}});
    }
    frames.push_back({{"t_s", rounded(f.t_s)},
                      {"position_m", rounded(f.position_m)},
                      {"quaternion_xyzw", rounded(f.quaternion_xyzw)},
                      {"legs", std::move(legs)}});
  }
  return {{"geometry",
           {{"trunk_vertices_m", std::move(vertices)},
            {"trunk_height_m", robot::kTrunkHeight_m},
            {"foot_radius_m", robot::kFootRadius_m},
            {"segment_radius_m", robot::kSegmentRadius_m},
            {"torque_limit_Nm", robot::kServoTorqueLimit_Nm}}},
          {"samples", replay.samples},
          {"commanded_m", rounded_points(replay.commanded_m)},
          {"waypoints_m", rounded_points(replay.waypoints_m)},
          {"terrain", replay.terrain ? terrain_json(*replay.terrain) : nlohmann::json(nullptr)},
          {"max_frames_per_s", kReplayMaxFramesPerSecond},
          {"frames", std::move(frames)}};
}

std::vector<RunSample> read_run_samples(const std::filesystem::path& lcmlog) {
  return read_run_samples_from_bytes(telemetry::read_log_file(lcmlog), lcmlog.string());
}

std::vector<RunSample> read_run_samples_from_bytes(std::string_view log, const std::string& name) {
  telemetry::LcmLogReader reader(log);
  struct Partial {
    RunSample sample;
    unsigned parts = 0;  // bit 0 trunk, 1 joints, 2 commands
  };
  std::map<std::int64_t, Partial> by_utime;
  std::map<std::int64_t, boogie_lcm::host_command_t> hosts;
  const auto decode = [&](const telemetry::LcmLogEvent& e, auto& m) {
    if (telemetry::decode_checked(m, e.data, e.datalen) < 0) {
      throw std::runtime_error("a message on " + e.channel + " in '" + name + "' does not decode");
    }
  };
  for (const telemetry::LcmLogEvent* e = reader.next(); e != nullptr; e = reader.next()) {
    if (e->channel == telemetry::kTrunkChannel) {
      boogie_lcm::trunk_state_t m{};
      decode(*e, m);
      Partial& p = by_utime[m.utime];
      for (std::size_t k = 0; k < 3; ++k) {
        p.sample.position_m[k] = m.position_m[k];
        p.sample.rpy_rad[k] = m.rpy_rad[k];
      }
      for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) p.sample.contact[leg] = m.contact[leg] != 0;
      p.parts |= 1U;
    } else if (e->channel == telemetry::kJointsChannel) {
      boogie_lcm::joint_states_t m{};
      decode(*e, m);
      Partial& p = by_utime[m.utime];
      for (std::size_t j = 0; j < robot::kNumJoints; ++j) p.sample.q_rad[j] = m.q_rad[j];
      p.parts |= 2U;
    } else if (e->channel == telemetry::kCommandsChannel) {
      boogie_lcm::commands_t m{};
      decode(*e, m);
      Partial& p = by_utime[m.utime];
      for (std::size_t j = 0; j < robot::kNumJoints; ++j) p.sample.tau_Nm[j] = m.tau_Nm[j];
      p.parts |= 4U;
    } else if (e->channel == telemetry::kHostChannel) {
      boogie_lcm::host_command_t m{};
      decode(*e, m);
      hosts[m.utime] = m;
    }
  }
  std::vector<RunSample> samples;
  auto host = hosts.begin();  // the next host message not yet in force
  const boogie_lcm::host_command_t* in_force = nullptr;
  for (auto& [utime, p] : by_utime) {
    while (host != hosts.end() && host->first <= utime) in_force = &(host++)->second;
    if (p.parts != 7U) continue;
    p.sample.t_s = static_cast<double>(utime) * 1e-6;
    if (in_force != nullptr) {
      p.sample.command = std::array<double, 2>{in_force->vx_mps, in_force->wz_rad_s};
      if (in_force->seeking != 0) p.sample.waypoint_m = std::array<double, 2>{in_force->waypoint_m[0], in_force->waypoint_m[1]};
    }
    samples.push_back(p.sample);
  }
  if (samples.empty()) {
    throw std::runtime_error("'" + name + "' holds no trunk, joint and torque telemetry of one time");
  }
  return samples;
}

std::optional<plant::TerrainConfig> read_run_terrain(const std::filesystem::path& lcmlog) {
  const std::string bytes = telemetry::read_log_file(lcmlog);
  telemetry::LcmLogReader reader(bytes);
  for (const telemetry::LcmLogEvent* e = reader.next(); e != nullptr; e = reader.next()) {
    if (e->channel != telemetry::kWorldChannel) continue;
    boogie_lcm::world_t m{};
    if (telemetry::decode_checked(m, e->data, e->datalen) < 0) {
      throw std::runtime_error("a message on " + e->channel + " in '" + lcmlog.string() + "' does not decode");
    }
    plant::TerrainConfig t;
    t.seed = static_cast<std::uint64_t>(m.terrain_seed);
    if (const std::string problem = plant::parse_terrain(m.terrain, t); !problem.empty()) throw std::runtime_error("'" + lcmlog.string() + "': " + problem);
    return t;
  }
  return std::nullopt;
}

}  // namespace boogie::cli
