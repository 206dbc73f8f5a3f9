// Walking in simulation: the firmware (the core's runner in its Linux port) drives the ODE plant
// over CAN buses, lock-stepped at the control rate (thesis 5-6) or in real time. Every path goes
// over the wire: by default the local bus, the firmware's node run by the walk's own thread (for
// `boogie walk`, tests and training); or the virtual bus, SocketCAN, a proxy, another process.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "boogie/bus/faults.hpp"
#include "boogie/bus/topology.hpp"
#include "boogie/common/can/e2e.hpp"
#include "boogie/core/controller.hpp"
#include "boogie/core/firmware_node.hpp"
#include "boogie/fw/control.hpp"
#include "boogie/fw/linux_firmware.hpp"
#include "boogie/host/command.hpp"
#include "boogie/nodes/plant_nodes.hpp"
#include "boogie/plant/plant.hpp"
#include "boogie/plant/sensors.hpp"

namespace boogie::walk {

using ControllerKind = fw::ControllerKind;

/// The shortest time off the ground that makes the next contact a step (a touchdown) [s];
/// shorter is chatter. A swing lasts half an oscillation at ω_sw: 0.5 s under earth gravity
/// (longer under mars and moon, the controller Froude-scaled), of which the foot is off the
/// ground for most. A contact that flickers in stance (a foot sliding or rocking over the ODE
/// contact's margin) is off for 1-14 ms, a swing or a re-lift for more than 160 ms (measured in
/// the walks' traces, docs/ARCHITECTURE.md, "Walking"). 20 ms sits between the two.
inline constexpr double kMinSwing_s = 0.020;

/// Episode stopping criteria (thesis 4.6); thresholds are configuration.
struct DoneCriteria {
  double max_lateral_m = 1.0;
  double min_cg_height_m = 0.02;   ///< below: fallen (the trunk's underside is 5 mm above its CG)
  double max_cg_height_m = 0.30;   ///< above: jumped
  double max_abs_roll_rad = 0.7854;
  double max_abs_pitch_rad = 0.7854;
  double max_abs_yaw_rad = 1.5708;
  bool trunk_contact = true;        ///< the trunk on the ground
  /// A coxa, femur or tibia on the ground: the thesis' "any of the 18 joints touches the ground",
  /// for its flat ground. On a heightfield (rough, steps, mixed) a walk ignores it: a shin that
  /// catches a block's edge has stumbled, not fallen (the summary counts it).
  bool leg_contact = true;
};

/// The criterion that fired, or nullopt. Heights are above the ground under the CG.
std::optional<std::string> check_done(const DoneCriteria& criteria, const plant::PlantState& s, double ground_height_m);

/// BusSetup::can_url for the in-process bus (bus/local_bus.hpp): the fastest bus path, one thread.
inline const std::string kLocalBusUrl = "local";

struct BusSetup {
  /// kLocalBusUrl (in this process and thread: lock-step, the firmware here, no faults),
  /// "virtual:NAME" (served here: buses NAME-<bus>) or "socketcan:IFACE" (IFACE, IFACE+1, ...
  /// for several buses); empty: a virtual bus named after this process.
  std::string can_url = kLocalBusUrl;
  bus::Topology topology = bus::Topology::default_fd();
  nodes::PlantNodesConfig nodes{};
  core::FirmwareNodeConfig firmware{};
  /// False: the firmware is another process (`boogie fw`) on the same buses; the plant waits up
  /// to `firmware_wait_s` for its heartbeat on every bus before the first tick.
  bool firmware_in_process = true;
  double firmware_wait_s = 30.0;
  /// Real time: ticks paced by the wall clock (a tick whose commands miss the next tick's start
  /// is a deadline miss) on a real-time virtual bus; not reproducible. Otherwise lock-step.
  bool real_time = false;
  /// If set, every frame of every bus is logged there in candump log format, one file per bus
  /// (<bus>.log), written to a temporary and renamed when the walk ends.
  std::optional<std::string> log_dir;
  /// Faults the virtual buses inject (bus/faults.hpp; lock-step only), and the servo nodes that
  /// stop and restart.
  bus::FaultPlan faults{};
  /// Empty: the firmware is on the plant's buses. Otherwise the firmware's own buses, the same
  /// kinds of URL as `can_url` (served here if virtual): a proxy node (bus/proxy.hpp) carries
  /// every frame between them and the plant's, and it injects `faults` — on any bus, SocketCAN
  /// too. Lock-step only.
  std::string firmware_can_url;
  /// Test-only: rewrites what the firmware in this process sends (fw::TestSeam), to show that the
  /// torque checks fail when the limit is broken.
  fw::TestSeam firmware_test_seam;
};

/// What the firmware runs (fw::ControlSpec: controller, its configuration, gait, μ, θ_h^k) and
/// the world it walks in.
struct WalkSpec : fw::ControlSpec {
  double duration_s = 10.0;
  int substeps = 1;                    ///< physics steps per control tick
  plant::PlantConfig plant{};
  plant::SensorConfig sensors{};       ///< ideal by default; the controller reads the encoders through it
  DoneCriteria done{};
  double settle_s = 1.0;               ///< metrics that judge the gait ignore this first stretch
  /// The trace keeps every tick up to this many samples, then every k-th tick so that it stays
  /// within it (a 10 s walk keeps all 10,000; an hour keeps every 18th); 0: no trace. Metrics
  /// use every tick.
  std::size_t max_trace_samples = 200000;
  BusSetup bus{};
  /// A host on the bus (a script or a mission), its frames sent with the plant's; null: none, and
  /// the firmware walks its start command (or what a host process, `boogie host`, commands). A
  /// commanded walk turns and drifts by design: the yaw and lateral isdone criteria do not apply
  /// to it, nor from the first motion frame of a host process on.
  std::shared_ptr<const host::HostPlan> host;
};

/// What the firmware's node has decoded of a tick's frames: the wire's quantisation, the servos'
/// and feet's frames every tick, the IMU's every 4th (the protocol's periods).
struct FirmwareView {
  core::JointSensors<double> joints;
  core::BodySensors<double> body;
  core::MotionCommand<double> command;  ///< the host's command in force (what a conditioned policy observes)
};

/// The firmware's part of a walk spec: what its controller runs.
inline const fw::ControlSpec& control_spec(const WalkSpec& spec) { return spec; }

/// One control tick of the record.
struct WalkSample {
  double t_s;
  std::array<double, 3> position_m;
  std::array<double, 3> rpy_rad;
  plant::JointArray q_rad;
  plant::JointArray q_ref_rad;
  plant::JointArray tau_Nm;
  std::array<bool, robot::kNumLegs> contact;
  /// The controller's oscillators, CPG input and policy action, where the firmware runs in this
  /// process (not for a firmware process: `boogie fw` records its own).
  std::optional<fw::ControlState> control;
  std::optional<host::HostCommand> command;  ///< what the host commanded at this tick (a commanded walk)
  /// A mission's waypoint being sought (x, y from the start [m]); none once all are reached.
  std::optional<std::pair<double, double>> waypoint;
};

/// How a command segment was tracked (WalkSpec::host's script). Measured after the first
/// kTrackingSettle_s of the segment, one value per CPG cycle (the cycle's mean), so that the sway
/// within a stride does not count: vx along the heading, ωz the heading's rate.
struct CommandTracking {
  double t_start_s = 0.0;
  double t_end_s = 0.0;
  std::string mode;
  double vx_command_mps = 0.0;    ///< what the robot should do: the row's command when it walks, 0 in any other mode
  double wz_command_rad_s = 0.0;
  int cycles = 0;  ///< whole CPG cycles measured
  std::optional<double> vx_rms_error_mps;  ///< nullopt: no whole cycle after the settling
  std::optional<double> wz_rms_error_rad_s;
  std::optional<double> vx_mean_mps;
  std::optional<double> wz_mean_rad_s;
};
inline constexpr double kTrackingSettle_s = 1.0;
inline constexpr double kMinTransportSpeed_mps = 0.01;

/// How a mission went (WalkSpec::host's mission).
struct MissionReport {
  std::vector<std::pair<double, double>> waypoints;
  std::size_t reached = 0;
  bool all_reached = false;
  double path_error_rms_m = 0.0;  ///< distance of the CG to the path, over every tick
  double path_error_max_m = 0.0;
  double end_error_m = 0.0;       ///< the CG's distance from the last waypoint at the end
};

/// What the buses carried.
struct BusReport {
  std::string path;  ///< "virtual", "socketcan" or "local"
  bool proxy = false;  ///< the firmware on its own buses, behind a proxy node (BusSetup::firmware_can_url)
  bool real_time = false;
  std::uint32_t deadline_misses = 0;  ///< real time: ticks whose commands came more than a period after their SYNC
  std::uint32_t plant_overruns = 0;   ///< real time: ticks the plant started late (the simulation behind the wall clock)
  std::uint64_t frames_sent_by_plant = 0;
  std::uint64_t frames_received_by_plant = 0;
  std::uint32_t plant_unexpected = 0;
  std::uint32_t plant_rejected = 0;
  std::uint32_t servo_timeout_leg_ticks = 0;
  can::E2eCounters command_e2e{};   ///< at the servos
  can::E2eCounters plant_e2e{};     ///< every stream the plant's nodes check (commands, e-stop, heartbeats)
  /// The firmware's side (frames sent and heard, E2E at the firmware, SAFE entries), when it ran
  /// in this process; another process (`boogie fw`) reports its own.
  std::optional<fw::FirmwareReport> firmware;
  struct Bus {
    std::string name;
    std::uint64_t frames = 0;
    double load = 0.0;  ///< measured: busy time over the walk's time (virtual bus)
    std::uint64_t logged = 0;  ///< frames written to its candump log
    std::map<std::uint16_t, std::uint64_t> frames_by_id;  ///< as the bus counted them (virtual bus)
    bus::FaultCounters faults{};  ///< what its fault injection did (virtual bus or proxy)
  };
  std::vector<Bus> buses;
  /// Command latency, real time only: from the start of a tick (SYNC and feedback sent) to the
  /// last of its six commands delivered to the servos [s]. Lock-step waits for the commands by
  /// design, so it has none (nullopt).
  std::optional<double> latency_p50_s;
  std::optional<double> latency_p99_s;
  std::optional<double> latency_max_s;
};

struct WalkSummary {
  std::string physics = "ode";             ///< the engine that stepped it (plant::physics_name)
  std::string terrain = "flat";            ///< the ground, as plant::parse_terrain reads it
  std::uint64_t terrain_seed = 0;          ///< which ground of that kind (flat and slope have one)
  std::string reflex = "off";              ///< the firmware's knee reflexes, as --reflex reads them (reflex_spec)
  double distance_m = 0.0;                 ///< planar displacement of the CG, start to end
  double max_distance_from_start_m = 0.0;  ///< the CG's farthest planar distance from where it started
  double mean_forward_velocity_mps = 0.0;  ///< Δx / time
  double lateral_drift_m = 0.0;            ///< Δy
  double heading_change_rad = 0.0;         ///< Δyaw, unwrapped
  double cg_height_min_m = 0.0;            ///< above the ground under the CG, after settle_s
  double cg_height_max_m = 0.0;
  double max_abs_roll_rad = 0.0;
  double max_abs_pitch_rad = 0.0;
  /// Fraction of time each foot is loaded, over the last whole number of gait cycles that fits
  /// after settle_s (over all of it if not one cycle fits, or if the walk stopped early).
  std::array<double, robot::kNumLegs> duty_factor{};
  int stance_legs_min = 0;                 ///< fewest feet on the ground at any tick after settle_s
  double stance_3plus_fraction = 0.0;      ///< of the ticks after settle_s, those with ≥ 3 feet down
  /// Steps of each foot after settle_s: contact regained after at least kMinSwing_s off the ground.
  std::array<int, robot::kNumLegs> touchdowns{};
  /// Contact lost for less than kMinSwing_s and regained, per foot, after settle_s: chatter, not a step.
  std::array<int, robot::kNumLegs> contact_chatter{};
  /// Touchdowns of each foot per CPG cycle, over the duty factors' window of whole cycles (over
  /// all the time after settle_s if none fits): 1 for a regular gait; a foot that hops or steps
  /// twice shows above, one that drags below.
  std::array<double, robot::kNumLegs> touchdowns_per_cycle{};
  double gait_cycles = 0.0;                ///< CPG cycles in the time after settle_s (the touchdowns each foot owes)
  double max_abs_torque_Nm = 0.0;          ///< applied by the plant, after the servos' own clamp
  /// The torque limit, where a broken one would show (the plant's clamp hides it): the largest
  /// |torque| the firmware's controller computed, before the wire's quantisation and clamp
  /// (nullopt when the firmware is another process: `boogie fw` reports its own) ...
  std::optional<double> max_abs_controller_torque_Nm;
  /// ... and the largest that a command frame the servos accepted carried.
  double max_abs_command_torque_Nm = 0.0;
  bool fell = false;
  std::optional<std::string> done_reason;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  double real_time_factor = 0.0;
  double joint_rate_rms_rad_s = 0.0;       ///< over all joints and ticks after settle_s
  /// Mechanical work at the joints after settle_s: Σ over ticks and joints of |τ·q̇|·dt [J]
  /// (braking counted as spent, as a servo without regeneration spends it) ...
  double mechanical_energy_J = 0.0;
  double mean_mechanical_power_W = 0.0;    ///< ... over that time
  /// ... and per weight and distance: E / (m·g·d), d the CG's planar displacement after settle_s;
  /// none when it moved slower than kMinTransportSpeed_mps.
  std::optional<double> cost_of_transport;
  double max_penetration_m = 0.0;
  double leg_contact_s = 0.0;  ///< time a coxa, femur or tibia touched the ground (a stumble on a heightfield)
  std::optional<BusReport> bus;
  std::vector<CommandTracking> command_tracking;  ///< a scripted walk's segments
  std::optional<MissionReport> mission;
};

/// Called with each sample as the trace records it (live telemetry).
using SampleHook = std::function<void(const WalkSample&)>;

struct WalkResult {
  WalkSummary summary;
  std::vector<WalkSample> trace;
};

/// One cycle of the gait the spec walks [s]: a swing (half an oscillation at ω_sw) over 1 − β for
/// the CPG, 2 s for the validation gait. Duty factors are measured over whole cycles: a window
/// holding a fraction of one biases them (under moon gravity by up to 0.12 for the wave, whose
/// Froude-scaled cycle is 7.4 s).
double gait_cycle_s(const WalkSpec& spec);

/// The knee reflexes as `--reflex` reads them: "off", or e.g. "level:3,max:12" (degrees, 1/s;
/// hold and nose-up only when on).
std::string reflex_spec(const core::ReflexConfig& reflex);

/// How far a commanded walk got towards where its commands would have taken it: its displacement
/// along the commanded one, over the commanded one's length (the commands integrated from the
/// start pose, heading +x); nullopt when they would not have moved it 5 cm (standing, turning on
/// the spot). 1: all the way; the curriculum and `boogie eval`'s successes judge by it.
std::optional<double> command_progress(const WalkSummary& s);

/// A walk one control tick at a time, for loops that act between ticks (a policy, training).
class Walk {
 public:
  explicit Walk(const WalkSpec& spec);
  ~Walk();
  Walk(const Walk&) = delete;
  Walk& operator=(const Walk&) = delete;

  /// One control tick: the sensors' reading to the firmware, its torques to the plant, one (or
  /// `substeps`) physics steps, the metrics. False once the walk has ended (its duration, or an
  /// isdone criterion); then it does nothing.
  bool tick();
  /// The CPG's amplitude and lags from the next tick on (a policy's action; the validation gait
  /// ignores it).
  void set_input(const core::CpgInput<double>& input);
  long ticks_done() const;
  bool ended() const;
  const plant::PlantState& state() const;
  /// What the sensors read after the last tick (what the firmware gets next).
  const plant::SensorReadings& reading() const;
  /// What the firmware knows at the next tick: reading()'s frames, sent and decoded by its node
  /// now (the next tick() does not send them again). The local bus only: std::logic_error on
  /// another path.
  FirmwareView firmware_view();
  double ground_height_m() const;  ///< under the CG
  const std::optional<std::string>& done_reason() const;
  /// The firmware's state after the last tick, where it runs in this process (else nullopt).
  std::optional<fw::ControlState> control() const;
  /// Called with each sample as the trace records it.
  void on_sample(SampleHook hook);
  /// Ends the walk now (the summary's done_reason: "interrupted"; not a fall); the record holds
  /// every tick done.
  void stop();
  /// The summary and the trace; call once, at the end.
  WalkResult finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Runs one walk. `progress(fraction)` is called about every simulated second, `on_sample` with
/// each traced tick, if given; once `*stop` is set (a signal) the walk ends after the tick it is
/// in, as Walk::stop() says.
WalkResult run_walk(const WalkSpec& spec, const std::function<void(double)>& progress = {}, const SampleHook& on_sample = {},
                    const std::atomic<bool>* stop = nullptr);

}  // namespace boogie::walk
