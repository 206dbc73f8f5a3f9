// The 3D replay's data (tools/boogie/replay.hpp): the points are common/'s kinematics placed on
// the trunk's pose, the frames are at most 60 a simulated second, the log is read by time stamp.
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <string_view>
#include <unistd.h>
#include <vector>

#include <type_traits>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "boogie/common/kinematics.hpp"
#include "boogie/common/robot.hpp"
#include "boogie/telemetry/lcm_decode.hpp"
#include "boogie/telemetry/lcm_log.hpp"
#include "boogie/telemetry/lcm_log_reader.hpp"
#include "boogie_lcm/bus_stats_t.hpp"
#include "boogie_lcm/commands_t.hpp"
#include "boogie_lcm/joint_states_t.hpp"
#include "boogie_lcm/policy_action_t.hpp"
#include "boogie_lcm/trunk_state_t.hpp"
#include "boogie_lcm/world_t.hpp"
#include "replay.hpp"

namespace boogie::cli {
namespace {

using Matrix3 = std::array<std::array<double, 3>, 3>;

Matrix3 multiply(const Matrix3& a, const Matrix3& b) {
  Matrix3 c{};
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = 0; j < 3; ++j)
      for (std::size_t k = 0; k < 3; ++k) c[i][j] += a[i][k] * b[k][j];
  return c;
}

/// Rz(yaw)·Ry(pitch)·Rx(roll), from the three elementary rotations.
Matrix3 zyx(const std::array<double, 3>& rpy) {
  const auto [r, p, y] = rpy;
  const Matrix3 rx{{{1, 0, 0}, {0, std::cos(r), -std::sin(r)}, {0, std::sin(r), std::cos(r)}}};
  const Matrix3 ry{{{std::cos(p), 0, std::sin(p)}, {0, 1, 0}, {-std::sin(p), 0, std::cos(p)}}};
  const Matrix3 rz{{{std::cos(y), -std::sin(y), 0}, {std::sin(y), std::cos(y), 0}, {0, 0, 1}}};
  return multiply(rz, multiply(ry, rx));
}

Point3 apply(const Matrix3& m, const Point3& v) {
  return {m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2], m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
          m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2]};
}

/// v rotated by the unit quaternion q (x, y, z, w): q v q*.
Point3 rotate(const std::array<double, 4>& q, const Point3& v) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  const Matrix3 m{{{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
                   {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
                   {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}}};
  return apply(m, v);
}

double distance(const Point3& a, const Point3& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }

#define EXPECT_POINT_NEAR(a, b, tol)     \
  do {                                   \
    EXPECT_NEAR((a)[0], (b)[0], tol);    \
    EXPECT_NEAR((a)[1], (b)[1], tol);    \
    EXPECT_NEAR((a)[2], (b)[2], tol);    \
  } while (false)

RunSample standing(double t_s) {
  RunSample s;
  s.t_s = t_s;
  s.position_m = {0.0, 0.0, 0.1};
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    s.q_rad[robot::joint_index(leg, robot::Joint::kKnee)] = 10.0 * robot::kDegToRad;
    s.q_rad[robot::joint_index(leg, robot::Joint::kAnkle)] = -90.0 * robot::kDegToRad;
  }
  return s;
}

// common/'s sin and cos are polynomials good to ~1e-11 (math.hpp): against std::sin and std::cos,
// and against exact lengths, points agree to 1e-10 m.
constexpr double kTrigTolerance_m = 1e-10;

TEST(Replay, ZeroPoseHasTheHipsOnTheHexagonAndEachTibiaStraightDown) {
  const double h = 0.2;
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    const ReplayLeg l = leg_in_world(leg, {0.0, 0.0, h}, {0.0, 0.0, 0.0}, 0.0, 0.0, -M_PI / 2);
    const double m = robot::mount_angle_rad(leg);
    const Point3 out{std::cos(m), std::sin(m), 0.0};  // radially outward
    const double r = robot::kTrunkOuterRadius_m;
    EXPECT_POINT_NEAR(l.hip_m, (Point3{r * out[0], r * out[1], h}), kTrigTolerance_m);
    const double coxa_r = r + robot::kCoxaLength_m * std::cos(robot::kCoxaInclination_rad);
    const double knee_z = h + robot::kCoxaLength_m * std::sin(robot::kCoxaInclination_rad);
    EXPECT_POINT_NEAR(l.knee_m, (Point3{coxa_r * out[0], coxa_r * out[1], knee_z}), kTrigTolerance_m);
    const double ankle_r = coxa_r + robot::kFemurLength_m;  // the femur horizontal
    EXPECT_POINT_NEAR(l.ankle_m, (Point3{ankle_r * out[0], ankle_r * out[1], knee_z}), kTrigTolerance_m);
    EXPECT_POINT_NEAR(l.foot_m, (Point3{ankle_r * out[0], ankle_r * out[1], knee_z - robot::kTibiaLength_m}), kTrigTolerance_m);
  }
}

TEST(Replay, EveryPointIsTheKinematicsPlacedOnTheTrunksPose) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-0.4, 0.4), pos(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    RunSample s;
    s.t_s = 0.001;
    s.position_m = {pos(rng), pos(rng), 0.1 + 0.05 * pos(rng)};
    s.rpy_rad = {angle(rng), angle(rng), 4.0 * angle(rng)};
    for (double& q : s.q_rad) q = angle(rng);
    const std::vector<RunSample> one{s};
    const Replay replay = make_replay(one);
    ASSERT_EQ(replay.frames.size(), 1U);
    const ReplayFrame& f = replay.frames[0];
    const Matrix3 r = zyx(s.rpy_rad);
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      const std::size_t i = robot::joint_index(leg, robot::Joint::kHip);
      const auto p = kinematics::leg_points<double>(leg, s.q_rad[i], s.q_rad[i + 1], s.q_rad[i + 2]);
      const auto world = [&](const kinematics::Vec3<double>& v) {
        const auto b = kinematics::leg_to_body(leg, v);
        const Point3 d = apply(r, {b.x, b.y, b.z});
        return Point3{s.position_m[0] + d[0], s.position_m[1] + d[1], s.position_m[2] + d[2]};
      };
      const ReplayLeg& l = f.legs[leg];
      EXPECT_POINT_NEAR(l.hip_m, world({}), 1e-12);
      EXPECT_POINT_NEAR(l.knee_m, world(p.knee), 1e-12);
      EXPECT_POINT_NEAR(l.ankle_m, world(p.ankle), 1e-12);
      EXPECT_POINT_NEAR(l.foot_m, world(p.foot), 1e-12);
      // A rigid leg: the segments keep their lengths in any pose.
      EXPECT_NEAR(distance(l.hip_m, l.knee_m), robot::kCoxaLength_m, kTrigTolerance_m);
      EXPECT_NEAR(distance(l.knee_m, l.ankle_m), robot::kFemurLength_m, kTrigTolerance_m);
      EXPECT_NEAR(distance(l.ankle_m, l.foot_m), robot::kTibiaLength_m, kTrigTolerance_m);
    }
    // The quaternion is the same rotation, and the plant's reading of it gives back roll, pitch, yaw.
    const Point3 v{0.3, -0.2, 0.7};
    EXPECT_POINT_NEAR(rotate(f.quaternion_xyzw, v), apply(r, v), 1e-12);
    const Matrix3 back = {{rotate(f.quaternion_xyzw, {1, 0, 0}), rotate(f.quaternion_xyzw, {0, 1, 0}), rotate(f.quaternion_xyzw, {0, 0, 1})}};
    // back[c] is column c of the rotation matrix.
    EXPECT_NEAR(std::atan2(back[1][2], back[2][2]), s.rpy_rad[0], 1e-12);
    EXPECT_NEAR(std::asin(-back[0][2]), s.rpy_rad[1], 1e-12);
    EXPECT_NEAR(std::atan2(back[0][1], back[0][0]), s.rpy_rad[2], 1e-12);
    EXPECT_POINT_NEAR(f.position_m, s.position_m, 0.0);
  }
}

// A commanded walk: the commanded path is the host's vx along the heading and ωz integrated from
// the first sample's pose, one point per frame; a mission's waypoints are placed from the start.
TEST(Replay, TheCommandedPathIsTheCommandIntegratedFromTheStart) {
  std::vector<RunSample> samples;
  for (int tick = 1; tick <= 2001; ++tick) {
    RunSample s = standing(tick * 1e-3);
    s.position_m[0] += 0.5;  // the start is not the origin, and faces +y
    s.rpy_rad[2] = robot::kPi / 2.0;
    s.command = tick <= 1001 ? std::array<double, 2>{0.2, 0.0} : std::array<double, 2>{0.2, 0.5};  // 1 s straight, 1 s on an arc
    s.waypoint_m = tick <= 1001 ? std::array<double, 2>{1.0, 2.0} : std::array<double, 2>{-1.0, 0.0};
    samples.push_back(s);
  }
  const Replay replay = make_replay(samples);
  ASSERT_EQ(replay.commanded_m.size(), replay.frames.size());
  const Point3 start = samples.front().position_m;
  EXPECT_POINT_NEAR(replay.commanded_m.front(), start, 0.0);
  // Straight along +y, then an arc of radius 0.4 m turning left.
  const double r = 0.2 / 0.5;
  EXPECT_NEAR(replay.frames.back().t_s, 1.990, 1e-9);  // the last frame: 0.01 s before the end
  // Each sample's command holds until the next: 1,001 ticks straight (samples 1..1001), then
  // 988 on the arc up to the last frame's sample (1990).
  const Point3 at_last_frame{start[0] - r * (1.0 - std::cos(0.5 * 0.988)), start[1] + 0.2002 + r * std::sin(0.5 * 0.988), start[2]};
  EXPECT_POINT_NEAR(replay.commanded_m.back(), at_last_frame, 1e-8);  // the midpoint rule: 2e-12 a tick
  ASSERT_EQ(replay.waypoints_m.size(), 2U);
  EXPECT_POINT_NEAR(replay.waypoints_m[0], (Point3{start[0] + 1.0, start[1] + 2.0, start[2]}), 0.0);
  EXPECT_POINT_NEAR(replay.waypoints_m[1], (Point3{start[0] - 1.0, start[1], start[2]}), 0.0);
  const nlohmann::json j = to_json(replay);
  EXPECT_EQ(j.at("commanded_m").size(), replay.frames.size());
  EXPECT_EQ(j.at("waypoints_m").size(), 2U);
  // No host: neither.
  for (RunSample& s : samples) s.command.reset();
  EXPECT_TRUE(make_replay(samples).commanded_m.empty());
}

TEST(Replay, KeepsAtMostSixtyFramesASimulatedSecond) {
  std::vector<RunSample> samples;
  for (int tick = 1; tick <= 2000; ++tick) samples.push_back(standing(tick * 1e-3));  // 2 s at 1 kHz
  const Replay replay = make_replay(samples);
  EXPECT_EQ(replay.samples, 2000U);
  ASSERT_EQ(replay.frames.size(), 118U);  // every 17th tick: 1/60 s is 16.7 ms
  EXPECT_DOUBLE_EQ(replay.frames.front().t_s, 1e-3);
  for (std::size_t i = 1; i < replay.frames.size(); ++i) {
    EXPECT_NEAR(replay.frames[i].t_s - replay.frames[i - 1].t_s, 0.017, 1e-9);
  }
  EXPECT_TRUE(make_replay({}).frames.empty());
  // A sparse trace keeps every sample.
  const std::vector<RunSample> sparse{standing(0.0), standing(0.05), standing(0.1)};
  EXPECT_EQ(make_replay(sparse).frames.size(), 3U);
}

TEST(Replay, TorqueIsItsFractionOfTheServoLimitAndContactsPassThrough) {
  RunSample s = standing(0.5);
  s.tau_Nm[robot::joint_index(1, robot::Joint::kHip)] = -0.5 * robot::kServoTorqueLimit_Nm;
  s.tau_Nm[robot::joint_index(1, robot::Joint::kKnee)] = 2.0 * robot::kServoTorqueLimit_Nm;
  s.tau_Nm[robot::joint_index(1, robot::Joint::kAnkle)] = NAN;
  s.contact[4] = true;
  const std::vector<RunSample> one{s};
  const ReplayFrame f = make_replay(one).frames.at(0);
  EXPECT_DOUBLE_EQ(f.legs[1].torque_fraction[0], 0.5);
  EXPECT_DOUBLE_EQ(f.legs[1].torque_fraction[1], 1.0);  // clamped
  EXPECT_DOUBLE_EQ(f.legs[1].torque_fraction[2], 1.0);  // unknown: drawn at the limit
  EXPECT_DOUBLE_EQ(f.legs[0].torque_fraction[0], 0.0);
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) EXPECT_EQ(f.legs[leg].contact, leg == 4);
}

TEST(Replay, SkipsSamplesItCannotDraw) {
  RunSample no_angles = standing(0.0);
  no_angles.q_rad[3] = NAN;  // as a firmware's own log has them
  const std::vector<RunSample> samples{no_angles, standing(0.1)};
  const Replay replay = make_replay(samples);
  ASSERT_EQ(replay.frames.size(), 1U);
  EXPECT_DOUBLE_EQ(replay.frames[0].t_s, 0.1);
}

TEST(Replay, JsonCarriesTheGeometryAndEveryFrame) {
  const std::vector<RunSample> samples{standing(0.0), standing(0.5)};
  const nlohmann::json j = to_json(make_replay(samples));
  ASSERT_EQ(j.at("frames").size(), 2U);
  EXPECT_EQ(j.at("samples"), 2);
  const nlohmann::json& g = j.at("geometry");
  ASSERT_EQ(g.at("trunk_vertices_m").size(), robot::kNumLegs);
  for (const auto& v : g.at("trunk_vertices_m")) {
    EXPECT_NEAR(std::hypot(v[0].get<double>(), v[1].get<double>()), robot::kTrunkOuterRadius_m, 1e-6);
  }
  EXPECT_DOUBLE_EQ(g.at("trunk_height_m"), robot::kTrunkHeight_m);
  EXPECT_DOUBLE_EQ(g.at("foot_radius_m"), robot::kFootRadius_m);
  EXPECT_DOUBLE_EQ(g.at("torque_limit_Nm"), robot::kServoTorqueLimit_Nm);
  const nlohmann::json& f = j.at("frames")[1];
  EXPECT_DOUBLE_EQ(f.at("t_s"), 0.5);
  ASSERT_EQ(f.at("legs").size(), robot::kNumLegs);
  const nlohmann::json& leg = f.at("legs")[2];
  for (const char* key : {"hip_m", "knee_m", "ankle_m", "foot_m"}) EXPECT_EQ(leg.at(key).size(), 3U) << key;
  EXPECT_TRUE(leg.at("contact").is_boolean());
  EXPECT_EQ(leg.at("torque_fraction").size(), 3U);
  EXPECT_EQ(f.at("quaternion_xyzw"), (nlohmann::json{0.0, 0.0, 0.0, 1.0}));
}

TEST(ReplayLog, ReadsTheTimeStampsThatCarryTrunkJointsAndTorques) {
  const auto path = std::filesystem::temp_directory_path() / ("boogie-replay-" + std::to_string(::getpid()) + ".lcmlog");
  {
    telemetry::LcmLogWriter log(path);
    for (std::int64_t utime : {1000, 2000}) {
      boogie_lcm::trunk_state_t trunk{};
      trunk.utime = utime;
      trunk.position_m[2] = 0.08;
      trunk.rpy_rad[2] = 0.25;
      trunk.contact[3] = 1;
      boogie_lcm::joint_states_t joints{};
      joints.utime = utime;
      joints.q_rad[robot::joint_index(3, robot::Joint::kAnkle)] = -1.5;
      boogie_lcm::commands_t commands{};
      commands.utime = utime;
      commands.tau_Nm[7] = static_cast<double>(utime) * 1e-3;
      log.publish(telemetry::kTrunkChannel, trunk, utime);
      log.publish(telemetry::kJointsChannel, joints, utime);
      log.publish(telemetry::kCommandsChannel, commands, utime);
    }
    boogie_lcm::trunk_state_t alone{};  // a trunk with no joints at its time: not a sample
    alone.utime = 3000;
    log.publish(telemetry::kTrunkChannel, alone, 3000);
    boogie_lcm::bus_stats_t bus{};  // another channel: skipped
    bus.utime = 3000;
    bus.bus = "can0";
    log.publish(telemetry::kBusChannel, bus, 3000);
    log.commit();
  }
  const std::vector<RunSample> s = read_run_samples(path);
  std::filesystem::remove(path);
  ASSERT_EQ(s.size(), 2U);
  EXPECT_DOUBLE_EQ(s[0].t_s, 1e-3);
  EXPECT_DOUBLE_EQ(s[1].t_s, 2e-3);
  EXPECT_DOUBLE_EQ(s[1].position_m[2], 0.08);
  EXPECT_DOUBLE_EQ(s[1].rpy_rad[2], 0.25);
  EXPECT_TRUE(s[1].contact[3]);
  EXPECT_FALSE(s[1].contact[2]);
  EXPECT_DOUBLE_EQ(s[1].q_rad[robot::joint_index(3, robot::Joint::kAnkle)], -1.5);
  EXPECT_DOUBLE_EQ(s[1].tau_Nm[7], 2.0);
}

// The ground the page draws: the terrain's own heights, on a 1 cm grid over the path and 0.6 m
// around it, and coarser rather than past kMaxTerrainSamples.
TEST(Replay, TheTerrainGridIsTheTerrainsHeightsOverThePath) {
  plant::TerrainConfig config;
  config.seed = 4;
  ASSERT_EQ(plant::parse_terrain("steps:0.03", config), "");
  std::vector<ReplayFrame> frames(2);
  frames[1].position_m = {2.0, -0.5, 0.08};
  const TerrainGrid g = terrain_grid(config, frames);
  EXPECT_EQ(g.spec, "steps:0.03");
  EXPECT_DOUBLE_EQ(g.step_m, 0.01);
  EXPECT_NEAR(g.x0_m, -0.6, 1e-12);
  EXPECT_NEAR(g.y0_m, -1.1, 1e-12);
  EXPECT_GE(g.x0_m + static_cast<double>(g.nx - 1) * g.step_m, 2.6 - g.step_m);
  EXPECT_GE(g.y0_m + static_cast<double>(g.ny - 1) * g.step_m, 0.6 - g.step_m);
  ASSERT_EQ(g.z_m.size(), g.nx * g.ny);
  const plant::Terrain terrain(config);
  int high = 0;
  for (std::size_t j = 0; j < g.ny; j += 7) {
    for (std::size_t i = 0; i < g.nx; i += 3) {
      const double z = terrain.height(g.x0_m + static_cast<double>(i) * g.step_m, g.y0_m + static_cast<double>(j) * g.step_m);
      EXPECT_DOUBLE_EQ(g.z_m[j * g.nx + i], z);
      high += z > 0.0 ? 1 : 0;
    }
  }
  EXPECT_GT(high, 100);  // the blocks are in it
  std::vector<ReplayFrame> far(2);
  far[1].position_m = {40.0, 20.0, 0.08};
  const TerrainGrid coarse = terrain_grid(config, far);
  EXPECT_LE(coarse.nx * coarse.ny, kMaxTerrainSamples);
  EXPECT_GT(coarse.step_m, 0.05);
}

TEST(ReplayLog, ReadsTheTerrainTheWorldChannelNames) {
  const auto path = std::filesystem::temp_directory_path() / ("boogie-world-" + std::to_string(::getpid()) + ".lcmlog");
  const auto write = [&](const std::string& spec) {
    telemetry::LcmLogWriter log(path);
    boogie_lcm::world_t w{};
    w.terrain = spec;
    w.terrain_seed = 9;
    w.gravity_mps2 = 3.721;
    log.publish(telemetry::kWorldChannel, w, 0);
    log.commit();
  };
  write("rough:0.02");
  const std::optional<plant::TerrainConfig> t = read_run_terrain(path);
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(plant::terrain_spec(*t), "rough:0.02");
  EXPECT_EQ(t->seed, 9U);
  write("lava");
  try {
    (void)read_run_terrain(path);
    ADD_FAILURE() << "a bad terrain was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("terrain 'lava': unknown"), std::string::npos) << e.what();
  }
  { telemetry::LcmLogWriter empty(path); empty.commit(); }
  EXPECT_FALSE(read_run_terrain(path).has_value());  // a log from before the channel
  std::filesystem::remove(path);
}

TEST(ReplayLog, RefusesAFileThatIsNoTelemetry) {
  const auto path = std::filesystem::temp_directory_path() / ("boogie-replay-" + std::to_string(::getpid()) + ".txt");
  { std::ofstream(path) << "not an LCM log\n"; }
  EXPECT_THROW(read_run_samples(path), std::runtime_error);
  std::filesystem::remove(path);
  EXPECT_THROW(read_run_samples(path), std::runtime_error);
}

// The readers of `boogie log`, `plot` and `view` read LCM logs from memory
// (telemetry::LcmLogReader) rather than through lcm::LogFile, which opens paths only: on a log as
// LCM writes it, with bytes before its first event or between two (where LCM drops the event
// before them and stops), cut short anywhere, or with a channel length LCM refuses, it reads the
// very events liblcm's own reader returns, and no more.
struct ReadEvent {
  std::int64_t eventnum, timestamp;
  std::string channel, data;
  bool operator==(const ReadEvent&) const = default;
};

std::vector<ReadEvent> events_by_liblcm(const std::filesystem::path& path) {
  lcm::LogFile log(path.string(), "r");
  EXPECT_TRUE(log.good());
  std::vector<ReadEvent> out;
  for (const lcm::LogEvent* e = log.readNextEvent(); e != nullptr; e = log.readNextEvent()) {
    out.push_back({e->eventnum, e->timestamp, e->channel, std::string(static_cast<const char*>(e->data), static_cast<std::size_t>(e->datalen))});
  }
  return out;
}

std::vector<ReadEvent> events_from_memory(std::string_view bytes) {
  telemetry::LcmLogReader reader(bytes);
  std::vector<ReadEvent> out;
  for (const telemetry::LcmLogEvent* e = reader.next(); e != nullptr; e = reader.next()) {
    out.push_back({e->eventnum, e->timestamp, e->channel, std::string(static_cast<const char*>(e->data), static_cast<std::size_t>(e->datalen))});
  }
  return out;
}

TEST(LcmLogReader, ReadsTheEventsLiblcmReadsAndStopsWhereItStops) {
  const auto path = std::filesystem::temp_directory_path() / ("boogie-lcm-reader-" + std::to_string(::getpid()) + ".lcmlog");
  {
    telemetry::LcmLogWriter log(path);
    boogie_lcm::trunk_state_t trunk{};
    trunk.utime = 1000;
    trunk.position_m[2] = 0.08;
    log.publish(telemetry::kTrunkChannel, trunk, 1000);
    boogie_lcm::bus_stats_t bus{};
    bus.utime = 2000;
    bus.bus = "can1";
    log.publish(telemetry::kBusChannel, bus, 2000);
    boogie_lcm::commands_t commands{};
    commands.utime = 3000;
    log.publish(telemetry::kCommandsChannel, commands, 3000);
    log.commit();
  }
  const std::string log = telemetry::read_log_file(path);
  const std::vector<ReadEvent> all = events_by_liblcm(path);
  ASSERT_EQ(all.size(), 3U);
  EXPECT_EQ(all[1].channel, telemetry::kBusChannel);
  EXPECT_EQ(all[1].timestamp, 2000);
  EXPECT_EQ(events_from_memory(log), all);

  const auto same_as_liblcm = [&](const std::string& bytes, const std::string& what) {
    { std::ofstream(path, std::ios::binary) << bytes; }
    EXPECT_EQ(events_from_memory(bytes), events_by_liblcm(path)) << what;
  };
  // Bytes before the first event and between events, a sync word's first bytes among them.
  const std::size_t second = log.find("\xED\xA1\xDA\x01", 4);
  ASSERT_NE(second, std::string::npos);
  same_as_liblcm("junk\xED\xA1" + log, "bytes before the first event");
  EXPECT_EQ(events_from_memory("junk\xED\xA1" + log), all);
  same_as_liblcm(log.substr(0, second) + "\xED\xA1\xDA" + log.substr(second), "bytes between events");
  same_as_liblcm(log + "\xED\xA1\xDA", "bytes after the last event");
  same_as_liblcm(log + "\xED\xA1\xDA\x02", "four bytes after the last event");
  // Cut short anywhere: in a sync word, a header, a channel, a message.
  for (std::size_t n = 0; n < log.size(); ++n) same_as_liblcm(log.substr(0, n), "cut to " + std::to_string(n) + " bytes");
  // The second event's channel length (after the sync word, event number and timestamp) out of
  // LCM's range [1, 999]: both stop there.
  for (std::uint32_t len : {0U, 1000U, 0xFFFFFFFFU}) {
    std::string bad = log;
    for (std::size_t i = 0; i < 4; ++i) bad[second + 20 + i] = static_cast<char>(len >> (24 - 8 * i));
    same_as_liblcm(bad, "channel length " + std::to_string(len));
  }
  std::filesystem::remove(path);

  // A data length past the bytes there are (LCM's reader callocs it before it finds out: 2 GiB
  // here): the events before it, and no allocation.
  std::string huge = log;
  const std::size_t data_len_at = second + 24;
  for (std::size_t i = 0; i < 4; ++i) huge[data_len_at + i] = static_cast<char>(0x7FFFFFFFU >> (24 - 8 * i));
  const std::vector<ReadEvent> before = events_from_memory(huge);
  ASSERT_EQ(before.size(), 1U);
  EXPECT_EQ(before[0], all[0]);
}

// Found by tests/fuzz/fuzz_lcm_log: lcm-gen's decoders size a string or array from the length
// in the message before checking it against the bytes (a string length of 0 threw
// std::length_error out of `boogie log`; n = 2^31 − 1 asked for 16 GiB). decode_checked refuses
// both as a message that does not decode, and decodes what is whole as before.
TEST(LcmDecode, RefusesLengthsTheMessageDoesNotHold) {
  const auto encoded = [](const auto& m) {
    std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
    EXPECT_EQ(m.encode(b.data(), 0, static_cast<int>(b.size())), static_cast<int>(b.size()));
    return b;
  };
  const auto set_int32_at_16 = [](std::vector<std::uint8_t> b, std::uint32_t v) {  // after the type hash and utime
    for (std::size_t i = 0; i < 4; ++i) b[16 + i] = static_cast<std::uint8_t>(v >> (24 - 8 * i));
    return b;
  };
  boogie_lcm::policy_action_t action{};
  action.n = 3;
  action.action = {0.1, -0.2, 0.3};
  const std::vector<std::uint8_t> good_action = encoded(action);
  boogie_lcm::policy_action_t a{};
  EXPECT_EQ(telemetry::decode_checked(a, good_action.data(), static_cast<int>(good_action.size())), static_cast<int>(good_action.size()));
  EXPECT_EQ(a.action, action.action);
  for (std::uint32_t n : {0xFFFFFFFFU, 0x7FFFFFFFU, 4U}) {
    const std::vector<std::uint8_t> bad = set_int32_at_16(good_action, n);
    EXPECT_EQ(telemetry::decode_checked(a, bad.data(), static_cast<int>(bad.size())), -1) << n;
  }
  // A message whose one string follows the utime: decoded whole, refused with a length that lies.
  const auto one_string = [&](auto& message, std::string& field, const char* text,
                              const std::string& (*read)(const std::remove_reference_t<decltype(message)>&)) {
    field = text;
    const std::vector<std::uint8_t> good = encoded(message);
    std::remove_reference_t<decltype(message)> m{};
    EXPECT_EQ(telemetry::decode_checked(m, good.data(), static_cast<int>(good.size())), static_cast<int>(good.size()));
    EXPECT_EQ(read(m), text);
    for (std::uint32_t len : {0U, 0xFFFFFFFFU, 0x7FFFFFFFU}) {
      const std::vector<std::uint8_t> bad = set_int32_at_16(good, len);
      EXPECT_EQ(telemetry::decode_checked(m, bad.data(), static_cast<int>(bad.size())), -1) << text << " " << len;
    }
  };
  boogie_lcm::bus_stats_t stats{};
  one_string(stats, stats.bus, "can0", [](const boogie_lcm::bus_stats_t& m) -> const std::string& { return m.bus; });
  boogie_lcm::world_t world{};
  one_string(world, world.terrain, "steps:0.02", [](const boogie_lcm::world_t& m) -> const std::string& { return m.terrain; });
  // host_command_t: three strings, each a length that may lie (the fuzzer's find was the third).
  boogie_lcm::host_command_t command{};
  command.action = "walk";
  command.gait = "tripod";
  command.mode = "walk";
  const std::vector<std::uint8_t> good_command = encoded(command);
  boogie_lcm::host_command_t c{};
  EXPECT_EQ(telemetry::decode_checked(c, good_command.data(), static_cast<int>(good_command.size())), static_cast<int>(good_command.size()));
  EXPECT_EQ(c.mode, "walk");
  const std::size_t gait_at = 16 + 4 + 5;              // after "walk" and its NUL
  const std::size_t mode_at = gait_at + 4 + 7 + 16;    // after "tripod", its NUL, vx and ωz
  for (std::size_t at : {std::size_t{16}, gait_at, mode_at}) {
    for (std::uint32_t len : {0U, 0xFFFFFFFFU, 0x7FFFFFFFU}) {
      std::vector<std::uint8_t> bad = good_command;
      for (std::size_t i = 0; i < 4; ++i) bad[at + i] = static_cast<std::uint8_t>(len >> (24 - 8 * i));
      EXPECT_EQ(telemetry::decode_checked(c, bad.data(), static_cast<int>(bad.size())), -1) << at << " " << len;
    }
  }
}

}  // namespace
}  // namespace boogie::cli
