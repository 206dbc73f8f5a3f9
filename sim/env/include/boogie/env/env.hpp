// The thesis' reinforcement-learning environment (chapters 4 and 6): an episode resets Boogie to
// its initial pose and runs `steps` steps of `sample_s` each; a step applies the action to the
// CPG through the firmware core and advances the plant over the control ticks in between (the
// walk's own loop, in-process path). Observation (4.4.1) and action (4.4.2) as the thesis, the
// reward of eq. 4.1 with table 6.3's weights, isdone (4.6) from the walk's criteria.
#pragma once

#include <algorithm>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "boogie/core/policy_io.hpp"
#include "boogie/walk/walk.hpp"

namespace boogie::env {

using core::action_size;
using core::ActionSpace;

/// What the observation holds.
enum class Observation : std::uint8_t {
  /// Thesis 4.4.1: also the trunk's position (from the start) and velocity, which only the
  /// simulation knows. A policy that sees them can be trained and evaluated, not exported.
  kThesis,
  /// What the firmware receives (core::observe): the thesis' without position and velocity.
  kFirmware,
};

/// Eq. 4.1: r = w_vx·v_x + w_Δt·T_sample/T_s − w_y·(y − y₀)² − w_z·(z − z₀)² − w_pitch·pitch².
struct RewardWeights {
  double vx = 2.0;      ///< table 6.3
  double dt = 0.6;      ///< table 6.3
  double y = 0.9;       ///< table 6.3
  double z = 0.4;       ///< table 6.3
  /// Not given by the thesis. 1, of the order of w_y: a 0.1 rad pitch held for a whole episode
  /// costs 2, a tenth of what walking at 0.1 m/s earns (docs/ARCHITECTURE.md, "Learning").
  double pitch = 1.0;
};

/// Eq. 4.1's five terms for one step, each already weighted (their sum is the thesis' reward).
struct RewardTerms {
  double forward = 0.0;  ///< w_vx · v_x
  double alive = 0.0;    ///< w_Δt · T_sample / T_s
  double lateral = 0.0;  ///< −w_y · (y − y₀)²
  double height = 0.0;   ///< −w_z · (z − z₀)²
  double pitch = 0.0;    ///< −w_pitch · pitch²
  double sum() const { return forward + alive + lateral + height + pitch; }
};

/// Eq. 4.1 for a step of `sample_s` in an episode of `episode_s`: forward velocity over the step,
/// lateral and vertical offset from the start, pitch.
RewardTerms thesis_reward_terms(const RewardWeights& w, double sample_s, double episode_s, double vx_mps, double dy_m, double dz_m,
                                double pitch_rad);

/// Extra terms of the training reward (the default preset's fix for the thesis' "micro
/// vibrations"): the reported reward is always eq. 4.1 alone.
struct Shaping {
  double action_rate = 0.0;  ///< × ‖a_t − a_{t−1}‖² (actions in [−1, 1])
  double joint_rate = 0.0;   ///< × mean over joints of (q̇ / 10 rad/s)²
  double few_feet = 0.0;     ///< × the step's share of ticks with fewer than 3 feet down (hopping)
};

/// The action as a change around a nominal gait (the default preset): a = 0 is the CPG's tuned
/// amplitude and the gait's aligned lag, a = ±1 is ± the span. Off: the thesis' mapping,
/// μ = (a + 1)/2 · μ_max and θ = a · θ_max.
struct ResidualAction {
  bool on = false;
  double mu_nominal = 1.0;
  double mu_span = 0.5;
  double theta_span_rad = 0.5235987755982988;  ///< π/6
};

/// Per-episode perturbations, drawn from the episode's seed (0 or false: off).
struct Randomisation {
  double mass_fraction = 0.0;      ///< every body's mass × U(1 − f, 1 + f)
  double friction_fraction = 0.0;  ///< the ground's friction × U(1 − f, 1 + f)
  double gravity_fraction = 0.0;   ///< gravity × U(1 − f, 1 + f) (the controller keeps its own)
  bool sensor_noise = false;       ///< plant::SensorConfig::realistic
};

/// The gap between the simulator and a real robot (issue 22), drawn per episode from a stream of
/// its own (seeded from the episode's seed), so that turning one on changes no other draw. Each
/// 0 or false: off; a range's upper end 0: off.
struct SimToReal {
  bool real_servo = false;          ///< plant::ServoConfig::xm540 at U(11.1, 14.8) V: its torque–speed line, backlash
  double deadband_max_Nm = 0.0;     ///< a servo deadband U(0, max)
  double latency_max_s = 0.0;       ///< command latency U(0, max), the bus and the servo together
  double strength_fraction = 0.0;   ///< the servos' stall torque × U(1 − f, 1 + f)
  double payload_max = 0.0;         ///< a load of U(0, max) × the robot's mass on the trunk
  double friction_min = 0.0;        ///< the ground's friction U(min, max), in place of the preset's
  double friction_max = 0.0;
  double imu_bias_rad = 0.0;        ///< the IMU's attitude bias U(±b), its rates' U(±b/s)
  double push_max_N = 0.0;          ///< one horizontal shove of U(0, max) N in a random direction, 0.1 s at U(2, 8) s

  /// Issue 22's ranges: the XM540 from 11.1 to 14.8 V, deadband to 0.05 N·m, latency to 10 ms,
  /// strength ±15 %, payload to +50 %, friction 0.4–1.2, IMU bias to 1°, pushes to 10 N (a third
  /// of a metre a second on the 2.8 kg robot).
  static SimToReal issue22();
  bool operator==(const SimToReal&) const = default;
};

/// Training's terrain curriculum (issue 22). Level 0 is flat ground; at level k of `levels` each
/// episode's seed draws one of rough ground, blocks, a slope up, a slope down and mixed ground,
/// k/levels of the way to the hardest (max_height_m peak to peak, max_slope_deg). The trainer
/// moves the level after each episode: up one when it got up_progress of the way its command
/// would have taken it (walk::command_progress) without a fall, down one under down_progress or
/// on a fall (legged_gym's rule: under half goes down).
struct TerrainCurriculum {
  bool on = false;
  int levels = 10;
  double max_height_m = 0.04;  ///< half the 8 cm hip height
  double max_slope_deg = 25.0;
  double up_progress = 0.8;
  double down_progress = 0.5;
};

/// The ground of an episode at `level` (clamped to 0..levels), drawn from `seed`.
plant::TerrainConfig curriculum_terrain(const TerrainCurriculum& c, int level, std::uint64_t seed);
/// The level after an episode at `level` that got `progress` of its way (nullopt: it was not
/// asked to go anywhere; the level stays) and did or did not fall.
int next_curriculum_level(const TerrainCurriculum& c, int level, std::optional<double> progress, bool fell);

/// `r` as text, every field named ("servo=xm540,deadband=0.05,..."; "none" when all are off),
/// what a training checkpoint keeps and parse_sim_to_real reads back exactly.
std::string sim_to_real_spec(const SimToReal& r);
/// Reads sim_to_real_spec's text; std::invalid_argument naming the field that is bad.
SimToReal parse_sim_to_real(const std::string& spec);

/// The host's commands in an episode: training draws them from the episode's seed (the firmware
/// hears them over the wire and the policy observes the one in force); an evaluation holds one
/// (walk.host). Off and no walk.host: the firmware walks its start command.
struct CommandSampling {
  bool on = false;
  double vx_min_mps = -0.1;  ///< at least the issue's −0.1 .. 0.35 m/s and ±0.6 rad/s
  double vx_max_mps = 0.35;
  double wz_max_rad_s = 0.6;
  double straight_share = 0.3;  ///< episodes with ωz = 0
  double spot_share = 0.1;      ///< episodes with vx = 0 (turning on the spot)
  double still_share = 0.05;    ///< episodes told to stand (both 0)
  double change_share = 0.5;    ///< episodes that get a second command, from U(3, 7) s on
};

/// The training reward under a command, in place of eq. 4.1's forward and lateral terms:
/// vx·(|c_v| − |v − c_v|) + wz·(|c_ω| − |ω − c_ω|) − lateral·v_lat², v along the heading and v_lat
/// across it, each the mean over the last gait cycle (as the acceptance measures it: a 50 ms
/// step's speed sways ±50 % within a stride, and |·| of a sway costs even a perfect mean).
/// Standing still under a moving command earns 0, tracking it earns what eq. 4.1 pays for that
/// speed (w_vx = 2), overshooting costs like undershooting; a wide-σ exp(−e²/σ) would pay standing
/// still nearly as much as walking.
struct CommandReward {
  double vx = 2.0;       ///< per m/s (eq. 4.1's w_vx)
  double wz = 1.0;       ///< per rad/s: 0.6 rad/s earns about what 0.3 m/s does
  double lateral = 2.0;  ///< per (m/s)²
};

/// CommandReward's terms for a step that moved `along_mps` and `across_mps` (the heading's axes)
/// and turned `wz_rad_s`, under the command (vx_mps, wz_cmd_rad_s).
double tracking_reward(const CommandReward& w, double vx_mps, double wz_cmd_rad_s, double along_mps, double across_mps, double wz_rad_s);

struct EnvConfig {
  /// The controller, the gait, the plant, the sensors, the isdone criteria and the path to the
  /// firmware (the presets: in-process, no trace); its duration is steps × sample_s.
  walk::WalkSpec walk{};
  ActionSpace action_space = ActionSpace::kTripod;
  Observation observation = Observation::kThesis;
  int steps = 200;           ///< table 6.4 (10 s)
  double sample_s = 0.05;    ///< T_sample, table 6.3
  double episode_s = 10.0;   ///< T_s, table 6.2
  double mu_max = 3.141592653589793;            ///< table 6.3
  double theta_max_rad = 2.0943951023931953;    ///< 2π/3, table 6.3
  ResidualAction residual{};
  /// The CPG gets u ← u + k·(a − u) each step (0 < k ≤ 1; 1: the action as it is).
  double action_smoothing = 1.0;
  RewardWeights reward{};
  Shaping shaping{};
  Randomisation randomisation{};
  SimToReal sim_to_real{};
  TerrainCurriculum curriculum{};
  CommandSampling commands{};
  CommandReward command_reward{};

  /// Every value from the thesis (tables 6.1-6.4): its controller preset, the tripod action,
  /// the raw action mapping, no shaping.
  static EnvConfig thesis();
  /// The project's default: what made the thesis fail fixed (docs/ARCHITECTURE.md, "Learning").
  static EnvConfig project_default();

  /// The action mapping as the firmware runs it (the nominal lag resolved for the gait).
  core::ActionMapping action_mapping() const;
};

/// Observation 4.4.1, each element in [−1, 1]: (kThesis only: trunk position from the start, 3,
/// and velocity, 3), then core::observe's: the 18 joint torques, roll/pitch/yaw and their rates,
/// 6 contacts, 18 joint angles, 18 joint rates, the previous action.
inline constexpr std::size_t kTrunkObservations = 6;
constexpr std::size_t observation_size(Observation o, ActionSpace a) {
  return (o == Observation::kThesis ? kTrunkObservations : 0) + core::observation_size(a);
}

struct StepResult {
  double reward = 0.0;         ///< what training maximises: eq. 4.1 plus the shaping terms
  double thesis_reward = 0.0;  ///< eq. 4.1 alone
  RewardTerms terms{};         ///< eq. 4.1's terms (they sum to thesis_reward)
  bool done = false;           ///< the episode ended: its steps, or isdone
  bool terminal = false;       ///< ended by isdone (not by time): no bootstrapping past it
  /// The action in force at the step's end, in [−1, 1]: the one given (clipped), or the one the
  /// firmware's own policy last gave (empty before its first).
  std::vector<double> action;
};

class Env {
 public:
  /// Throws std::invalid_argument for a configuration out of range (steps, sample, smoothing).
  explicit Env(const EnvConfig& config);
  ~Env();
  Env(const Env&) = delete;
  Env& operator=(const Env&) = delete;

  std::size_t observation_size() const { return env::observation_size(config_.observation, config_.action_space); }
  std::size_t action_size() const { return env::action_size(config_.action_space); }
  const EnvConfig& config() const { return config_; }

  /// A new episode in the initial pose; `seed` draws the randomisation, the sensor noise and
  /// the terrain. Returns the first observation.
  const std::vector<double>& reset(std::uint64_t seed);
  /// One step: `action` (action_size() values, clipped to [−1, 1]; non-finite counts as 0). With
  /// walk.policy set the firmware runs that policy itself: `action` must be empty (evaluation).
  StepResult step(std::span<const double> action);
  const std::vector<double>& observation() const { return obs_; }
  /// The host's command at time `t_s` of the episode (zero in any mode but walk; none: no host).
  std::optional<host::HostCommand> command_at(double t_s) const;
  /// The CPG input the last action gave.
  const core::CpgInput<double>& cpg_input() const { return input_; }
  /// The episode's walking metrics (as `boogie walk`'s summary) and trace; ends the episode.
  walk::WalkResult finish();
  int steps_done() const { return steps_; }
  /// The curriculum's level for the episodes reset() begins from now on (clamped; ignored when
  /// the curriculum is off).
  void set_terrain_level(int level) { terrain_level_ = std::clamp(level, 0, config_.curriculum.levels); }
  int terrain_level() const { return terrain_level_; }
  /// The episode's world as reset() drew it (its plant, sensors and host).
  const walk::WalkSpec& episode_spec() const { return episode_; }

  /// The CPG input an action gives (after smoothing), without stepping.
  core::CpgInput<double> to_cpg_input(std::span<const double> action_smoothed) const;

 private:
  void observe();

  EnvConfig config_;
  std::unique_ptr<walk::Walk> walk_;
  walk::WalkSpec episode_;
  int terrain_level_ = 0;
  std::vector<double> obs_;
  std::vector<double> action_prev_;   // as given (clipped), for the observation and the shaping
  std::vector<double> action_state_;  // smoothed
  core::CpgInput<double> input_{};
  core::ActionMap<double> map_{};
  std::shared_ptr<const host::HostPlan> plan_;  // the episode's host, if any
  Eigen::Vector3d start_m_ = Eigen::Vector3d::Zero();
  /// Where the trunk was (x, y, unwrapped yaw) at the end of each of the last gait cycle's steps,
  /// oldest first: the tracking reward's window.
  struct Place {
    double x_m, y_m, yaw_rad;
  };
  std::deque<Place> window_;
  std::size_t window_steps_ = 20;
  int steps_ = 0;
  int ticks_per_step_ = 50;
};

}  // namespace boogie::env
