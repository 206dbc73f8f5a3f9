// The 3D replay of a run (`boogie view`): a run's telemetry turned into what the page draws —
// per frame the trunk's pose, every leg's joint points in the world, foot contacts and the
// joints' torque as a fraction of the servo limit. Every point is computed here, from
// common/'s kinematics, so the page holds no geometry of its own (docs/ARCHITECTURE.md,
// "The 3D replay").
//
// World frame: the plant's, z up (trunk_state_t). Trunk attitude: roll, pitch, yaw about x, y, z
// applied as R = Rz(yaw)·Ry(pitch)·Rx(roll), the plant's reading of its quaternion.
#pragma once

#include <array>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "boogie/common/robot.hpp"
#include "boogie/plant/terrain.hpp"

namespace boogie::cli {

using Point3 = std::array<double, 3>;  ///< x, y, z [m]

/// One control tick of a run's telemetry: BOOGIE_TRUNK, BOOGIE_JOINTS and BOOGIE_COMMANDS of
/// one time stamp.
struct RunSample {
  double t_s = 0.0;
  Point3 position_m{};                                ///< the trunk's centre of mass, world
  std::array<double, 3> rpy_rad{};                    ///< roll, pitch, yaw
  std::array<bool, robot::kNumLegs> contact{};
  std::array<double, robot::kNumJoints> q_rad{};
  std::array<double, robot::kNumJoints> tau_Nm{};
  /// A commanded walk's host command in force (BOOGIE_HOST, the latest at or before this tick):
  /// vx along the heading [m/s] and the yaw rate [rad/s]; none: no host.
  std::optional<std::array<double, 2>> command;
  /// A mission's waypoint being sought, x and y from where the robot started [m].
  std::optional<std::array<double, 2>> waypoint_m;
};

struct ReplayLeg {
  Point3 hip_m{};    ///< world
  Point3 knee_m{};
  Point3 ankle_m{};
  Point3 foot_m{};   ///< the foot sphere's centre
  bool contact = false;
  /// |τ| / robot::kServoTorqueLimit_Nm of hip, knee, ankle, in [0, 1]: the colour of the coxa,
  /// the femur and the tibia (each link is coloured by the joint that drives it).
  std::array<double, robot::kJointsPerLeg> torque_fraction{};
};

struct ReplayFrame {
  double t_s = 0.0;
  /// The trunk's centre of mass, world: the "CG" of the walk's metrics, and the trail's point.
  Point3 position_m{};
  std::array<double, 4> quaternion_xyzw{};  ///< the trunk's attitude, body to world
  std::array<ReplayLeg, robot::kNumLegs> legs{};
};

/// The ground under a replay: plant::Terrain's heights on a regular grid over the CG's path.
struct TerrainGrid {
  std::string spec;       ///< as plant::parse_terrain reads it
  double x0_m = 0.0;      ///< the first sample's x and y, world
  double y0_m = 0.0;
  double step_m = 0.01;   ///< spacing of the samples in x and y
  std::size_t nx = 0;     ///< samples along x ...
  std::size_t ny = 0;     ///< ... and y
  std::vector<double> z_m;  ///< row by row: z_m[j * nx + i] at (x0 + i·step, y0 + j·step)
};

/// At most this many samples in a terrain grid (the step grows past 1 cm to keep within it).
inline constexpr std::size_t kMaxTerrainSamples = 250000;

struct Replay {
  std::vector<ReplayFrame> frames;  ///< in time order
  std::size_t samples = 0;          ///< the run's samples they were taken from
  /// A commanded walk: where the CG would be at each frame had it done exactly what the host
  /// commanded (vx along the heading, ωz), from the first sample's pose and height; else empty.
  std::vector<Point3> commanded_m;
  /// A mission's waypoints in the world, in the order sought, at the first sample's height.
  std::vector<Point3> waypoints_m;
  /// The ground when it is not flat (flat: the page's grid at z = 0).
  std::optional<TerrainGrid> terrain;
};

/// At most this many frames per simulated second: the page's refresh rate, no more.
inline constexpr double kReplayMaxFramesPerSecond = 60.0;

/// The world points of one leg for trunk pose (position_m, rpy_rad) and joint angles
/// hip, knee, ankle [rad] (forward kinematics of common/, placed on the trunk).
ReplayLeg leg_in_world(std::size_t leg, const Point3& position_m, const std::array<double, 3>& rpy_rad, double hip_rad,
                       double knee_rad, double ankle_rad);

/// The replay of `samples` (in time order): the first sample, then each sample at least
/// 1 / kReplayMaxFramesPerSecond after the last one kept; samples with a non-finite time, pose or
/// joint angle are skipped. A torque that is not finite is drawn at the limit. The commanded path
/// integrates every sample's command over the time to the next. Pure; no samples, no frames.
Replay make_replay(std::span<const RunSample> samples);

/// The heights of `terrain` over the frames' CG path and `margin_m` around it, every 1 cm (more
/// if the area needs more than kMaxTerrainSamples). No frames: an empty grid.
TerrainGrid terrain_grid(const plant::TerrainConfig& terrain, std::span<const ReplayFrame> frames, double margin_m = 0.6);

/// The replay as the page reads it (`/replay.json`): {"geometry": {...}, "frames": [...]}, the
/// geometry being the trunk's hexagon vertices in the body frame, its height, the foot and
/// segment radii and the torque limit.
nlohmann::json to_json(const Replay& replay);

/// The samples of an LCM log (a run's telemetry.lcmlog): the time stamps that carry all three of
/// BOOGIE_TRUNK, BOOGIE_JOINTS and BOOGIE_COMMANDS, in time order, each with BOOGIE_HOST's latest
/// command and waypoint (if any); other channels are skipped.
/// std::runtime_error naming the file if it cannot be read, a message does not decode, or no
/// time stamp carries all three.
std::vector<RunSample> read_run_samples(const std::filesystem::path& lcmlog);
/// The same from the log's bytes in memory (what read_run_samples reads the file into; the fuzz
/// target's entry), `name` naming it in the messages.
std::vector<RunSample> read_run_samples_from_bytes(std::string_view log, const std::string& name);
/// The ground an LCM log's BOOGIE_WORLD names; nullopt: the log has none (one from before the
/// channel, or a firmware's own). std::runtime_error naming the file if it names a bad terrain.
std::optional<plant::TerrainConfig> read_run_terrain(const std::filesystem::path& lcmlog);

}  // namespace boogie::cli
