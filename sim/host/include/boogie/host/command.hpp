// What a host commands, as the tools give it: one held command (`--command VX,WZ`), a script of
// timed commands (`--commands FILE.csv`), or a mission of waypoints followed by a path follower
// on the host's side (`--mission FILE`). The host node (host_node.hpp) puts it on the bus.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "boogie/common/can/protocol.hpp"
#include "boogie/core/gait.hpp"

namespace boogie::host {

/// What the host does at an instant. Besides the firmware's modes a script can make the host
/// fall silent (it sends nothing: the firmware's host timeout) or send an e-stop.
enum class Action : std::uint8_t { kIdle, kStand, kWalk, kSit, kSafe, kSilent, kEStop };

/// Parses "idle", "stand", "walk", "sit", "safe", "silent" or "estop".
std::optional<Action> parse_action(const std::string& name);
const char* action_name(Action a);
/// The mode frame an action sends (kSilent and kEStop send none).
std::optional<can::HostModeKind> mode_of(Action a);

struct HostCommand {
  Action action = Action::kWalk;
  core::Gait gait = core::Gait::kTripod;
  double vx_mps = 0.0;    ///< forward speed, body frame
  double wz_rad_s = 0.0;  ///< yaw rate
};

/// One row of a script: from t_s on (until the next row, or the walk's end) the host commands this.
struct Segment {
  double t_s = 0.0;
  HostCommand command;
};

/// The bounds a command line or a script is checked against: the firmware's own
/// (core::MotionConfig, Froude-scaled with the controller), which it would clamp to; the tools
/// refuse beyond them.
struct CommandBounds {
  double vx_min_mps;
  double vx_max_mps;
  double wz_max_rad_s;
};

/// "VX,WZ" (m/s, rad/s): std::invalid_argument naming the problem when it is not two numbers
/// within `bounds`.
HostCommand parse_command(const std::string& text, const CommandBounds& bounds);

/// A script: a header `t_s,vx_mps,wz_radps` or `t_s,vx_mps,wz_radps,mode`, then rows with
/// increasing times from 0 on. std::invalid_argument naming the file, the line and the problem
/// for anything else.
std::vector<Segment> read_script(const std::string& path, const CommandBounds& bounds);

/// A mission: x, y waypoints [m] in the world frame (the robot starts at the origin facing +x), a
/// line each (`x_m,y_m`, an optional header), at least one. std::invalid_argument as above.
std::vector<std::pair<double, double>> read_waypoints(const std::string& path);

/// The robot's pose in the plane, where the host learns it (in the simulator: the plant's, a
/// stand-in for the localisation a real host would run).
struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

/// Pure pursuit over the waypoints: steers towards the point one lookahead ahead on the path
/// (ωz = v·κ, κ = 2·sin α / L_d), turns in place first when that point is more than
/// `turn_in_place_rad` off the heading, slows near the last waypoint, and stands there.
struct FollowerConfig {
  double speed_mps = 0.2;          ///< cruising speed
  double lookahead_m = 0.25;       ///< L_d
  double reach_m = 0.1;            ///< a waypoint is reached within this distance
  double turn_in_place_rad = 0.9;  ///< beyond this bearing error: turn on the spot first
  double wz_max_rad_s = 0.5;
};

class PathFollower {
 public:
  PathFollower(std::vector<std::pair<double, double>> waypoints, const FollowerConfig& config);
  /// The command for the robot at `pose`; advances the waypoint being sought.
  HostCommand command(const Pose2& pose);
  bool done() const { return next_ >= waypoints_.size(); }
  std::size_t reached() const { return next_; }
  const std::vector<std::pair<double, double>>& waypoints() const { return waypoints_; }
  /// Distance from `pose` to the path (the polyline start → waypoints) [m].
  double path_error_m(const Pose2& pose) const;

 private:
  std::vector<std::pair<double, double>> waypoints_;  ///< preceded by the start (0, 0)
  FollowerConfig config_;
  std::size_t next_ = 1;  ///< index into waypoints_ of the one sought
};

/// What the host of a walk does: a script, or a mission with its follower. Data only; each walk
/// makes its own HostDriver from it.
struct HostPlan {
  std::vector<Segment> script;  ///< when no mission: the commands by time (empty: the robot's own start command)
  std::optional<std::vector<std::pair<double, double>>> mission;
  FollowerConfig follower{};
  core::Gait gait = core::Gait::kTripod;
};

/// A plan being carried out.
class HostDriver {
 public:
  explicit HostDriver(const HostPlan& plan);
  /// The command at time `t_s` for the robot at `pose`.
  HostCommand at(double t_s, const Pose2& pose);
  const PathFollower* follower() const { return follower_ ? &*follower_ : nullptr; }

 private:
  HostPlan plan_;
  std::size_t segment_ = 0;
  std::optional<PathFollower> follower_;
};

}  // namespace boogie::host
