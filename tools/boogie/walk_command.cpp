#include "walk_command.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "boogie/io/atomic_file.hpp"
#include "boogie/walk/walk.hpp"
#include "plot_command.hpp"
#include "policy_run.hpp"
#include "options.hpp"
#include "walk_output.hpp"
#include "stop_signal.hpp"
#include "walk_telemetry.hpp"
#include "boogie/bus/port.hpp"
#include "boogie/bus/topology.hpp"

namespace boogie::cli {

namespace {

struct WalkOptions {
  bool sim = false;  ///< `boogie sim`: the firmware is another process (`boogie fw`)
  ControlOptions control;
  BusOptions bus_options;
  WorldOptions world;
  std::string foot = "hemisphere";
  std::string stepper = "world";
  int substeps = 1;
  std::string out = "out/walk";
  bool json = false;
  bool sensor_noise = false;
  bool timing = false;
  bool no_plots = false;
  std::string mode = "lock-step";
  double wait_firmware_s = 30.0;
  std::string lcm_live;  ///< empty: the log file only
  std::string faults;    ///< empty: none
  std::string firmware_can;  ///< empty: the firmware on the plant's buses
  FirmwarePolicyOptions policy;
  std::string command;   ///< VX,WZ held for the whole walk
  std::string commands;  ///< a script
  std::string mission;   ///< a waypoint file
};

/// The host the options ask for, or null. Every value is checked against the firmware's own
/// bounds (Froude-scaled with the controller under another gravity).
std::shared_ptr<const host::HostPlan> host_plan(const WalkOptions& o, const walk::WalkSpec& spec) {
  const int given = (o.command.empty() ? 0 : 1) + (o.commands.empty() ? 0 : 1) + (o.mission.empty() ? 0 : 1);
  if (given == 0) return nullptr;
  if (given > 1) throw std::runtime_error("--command, --commands and --mission are alternatives: give one");
  if (spec.controller == walk::ControllerKind::kValidation) throw std::runtime_error("the validation gait takes no commands");
  const core::MotionConfig& m = spec.control.motion;
  const host::CommandBounds bounds{m.vx_min_mps, m.vx_max_mps, m.wz_max_rad_s};
  auto plan = std::make_shared<host::HostPlan>();
  plan->gait = spec.gait;
  try {
    if (!o.command.empty()) plan->script.push_back({0.0, host::parse_command(o.command, bounds)});
    if (!o.commands.empty()) plan->script = host::read_script(o.commands, bounds);
    if (!o.mission.empty()) {
      plan->mission = host::read_waypoints(o.mission);
      // The follower's speeds follow the firmware's bounds (Froude-scaled under another gravity).
      const double s = m.vx_max_mps / core::MotionConfig{}.vx_max_mps;
      plan->follower.speed_mps *= s;
      plan->follower.wz_max_rad_s = std::min(plan->follower.wz_max_rad_s * s, m.wz_max_rad_s);
    }
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  return plan;
}

walk::WalkSpec to_spec(const WalkOptions& o) {
  const ControlChoice control = resolve_control(o.control);
  walk::WalkSpec spec;
  static_cast<fw::ControlSpec&>(spec) = control.spec;
  spec.duration_s = control.duration_s;
  spec.plant.gravity_mps2 = control.gravity_mps2;
  apply_world_options(o.world, o.control.gait.seed, spec.plant);
  if (o.foot == "cross") spec.plant.foot = plant::FootShape::kCross;
  else if (o.foot != "hemisphere") throw std::runtime_error("unknown foot '" + o.foot + "' (hemisphere or cross)");
  if (o.stepper == "quick") spec.plant.stepper = plant::Stepper::kQuickStep;
  else if (o.stepper != "world") throw std::runtime_error("unknown stepper '" + o.stepper + "' (world or quick)");
  if (spec.plant.physics == plant::Physics::kMujoco && (o.foot != "hemisphere" || o.stepper != "world")) {
    throw std::runtime_error("--foot and --stepper are ODE's: the MuJoCo plant has the hemisphere foot and its own solver");
  }
  if (o.substeps < 1 || o.substeps > 20) throw std::runtime_error("substeps must be in 1..20, got " + std::to_string(o.substeps));
  if (o.sensor_noise) spec.sensors = plant::SensorConfig::realistic(o.control.gait.seed);
  spec.substeps = o.substeps;
  if (o.mode == "real-time") {
    spec.bus.real_time = true;
  } else if (o.mode != "lock-step") {
    throw std::runtime_error("unknown --mode '" + o.mode + "' (lock-step or real-time)");
  }
  // No --can: `boogie walk` runs on the local bus (in this process, the firmware's node driven by
  // the walk's own thread), or serves a virtual bus of its own for what the local bus cannot do
  // (real time, faults, a proxy); `boogie sim` takes SocketCAN vcan0 where it exists, else the
  // virtual bus `boogie fw` looks for by default.
  const BusChoice buses = resolve_bus(o.bus_options, !o.sim);
  spec.bus.topology = buses.topology;
  const bool needs_a_wire = spec.bus.real_time || !o.faults.empty() || !o.firmware_can.empty();
  spec.bus.can_url = !buses.can_url.empty() ? buses.can_url : o.sim ? bus::default_can_url() : needs_a_wire ? "" : walk::kLocalBusUrl;
  const bool local = spec.bus.can_url == walk::kLocalBusUrl;
  const auto need_lock_step_can = [&](const char* option) {
    if (spec.bus.real_time) throw std::runtime_error(std::string(option) + " needs --mode lock-step");
    if (local) throw std::runtime_error(std::string(option) + " needs a virtual bus or SocketCAN (--can virtual:NAME or socketcan:IFACE), not --can local");
  };
  if (spec.bus.real_time && local) {
    throw std::runtime_error("--mode real-time needs a virtual bus or SocketCAN (--can virtual:NAME or socketcan:IFACE), not --can local");
  }
  if (!o.firmware_can.empty()) {
    need_lock_step_can("--firmware-can");
    check_can_url("--firmware-can", o.firmware_can);
    spec.bus.firmware_can_url = o.firmware_can;  // the plant's buses: --can's, or the walk's own virtual ones
  }
  if (!o.faults.empty()) {
    need_lock_step_can("--faults");
    if (spec.bus.can_url.rfind("socketcan:", 0) == 0 && o.firmware_can.empty()) {
      throw std::runtime_error("--faults on SocketCAN goes through a proxy: give --firmware-can socketcan:IFACE (or --can virtual:NAME)");
    }
    std::vector<std::string> names;
    for (const bus::BusSpec& b : spec.bus.topology.buses) names.push_back(b.name);
    try {
      spec.bus.faults = bus::parse_faults(o.faults, names);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(e.what());
    }
  }
  if (o.sim) {
    if (!(o.wait_firmware_s > 0.0 && o.wait_firmware_s <= 3600.0)) {
      throw std::runtime_error("--wait-firmware must be in (0, 3600] s, got " + std::to_string(o.wait_firmware_s));
    }
    spec.bus.firmware_in_process = false;
    spec.bus.firmware_wait_s = o.wait_firmware_s;
  }
  spec.host = host_plan(o, spec);
  return spec;
}

void run(const WalkOptions& input) {
  WalkOptions o = input;
  // Under `boogie sim` the policy only places the robot in the pose the firmware's starts from.
  const FirmwarePolicy policy = firmware_policy(o.policy, o.control);
  walk::WalkSpec spec = to_spec(o);  // every option checked before anything is written
  spec.policy = policy.policy;  // the firmware runs it: 20 Hz inside its 1 kHz tick
  if (const std::string problem = o.lcm_live.empty() ? "" : telemetry::live_url_problem(o.lcm_live); !problem.empty()) {
    throw std::runtime_error("--lcm-live: " + problem);
  }
  const std::filesystem::path dir = prepare_out(o.out);
  // Open every output first: an unwritable directory fails here, before the simulation.
  io::AtomicFile summary(dir / "summary.json");
  io::AtomicFile timing(dir / "timing.json");
  io::AtomicFile csv(dir / "trace.csv");
  telemetry::LcmLogWriter lcm_log(dir / "telemetry.lcmlog");
  std::unique_ptr<telemetry::LcmLive> live;
  if (!o.lcm_live.empty()) live = std::make_unique<telemetry::LcmLive>(o.lcm_live);
  std::vector<telemetry::Publisher*> sinks{&lcm_log};
  if (live) sinks.push_back(live.get());
  WalkTelemetry telemetry(sinks, WalkTelemetry::Reward::kFromTrace);
  const bool tty = !o.json && ::isatty(::fileno(stderr));
  const auto progress = [&](double f) {
    if (tty) std::fprintf(stderr, "\r  simulating... %3.0f%%", 100.0 * f);
  };
  walk::WalkSpec run_spec = spec;
  run_spec.bus.log_dir = dir.string();  // candump logs, one per bus
  // SIGINT or SIGTERM: the walk ends after the tick it is in and everything up to it is written.
  const std::atomic<bool>& stop = catch_stop_signals();
  telemetry.world(run_spec.plant);
  const walk::WalkResult result = walk::run_walk(run_spec, progress, [&](const walk::WalkSample& s) { telemetry.sample(s); }, &stop);
  if (tty) std::fprintf(stderr, "\r%30s\r", "");

  csv.write(trace_csv(result));
  csv.commit();
  telemetry.finish(result);
  lcm_log.commit();
  summary.write(summary_json(result.summary, o.timing));
  summary.commit();
  char t[160];
  std::snprintf(t, sizeof t, "{\n  \"sim_time_s\": %.9g,\n  \"wall_time_s\": %.9g,\n  \"real_time_factor\": %.9g\n}\n",
                result.summary.sim_time_s, result.summary.wall_time_s, result.summary.real_time_factor);
  timing.write(t);
  timing.commit();
  if (!o.no_plots) {  // what `boogie plot DIR` draws of these, from the log just written
    const std::string title = o.control.controller == "validation" ? std::string("validation gait") : o.control.gait.gait + " gait";
    draw_run(dir / "telemetry.lcmlog", {}, dir, title + ", g = " + o.control.gravity + ", " + describe_world(o.world), {"cg", "footfall", "tracking"});
  }

  // A signal ended it: everything up to the last tick is written; the exit says why it stopped.
  const auto interrupted_exit = [] {
    if (stop_signal() != 0) throw CLI::RuntimeError(128 + stop_signal());
  };
  if (o.json) {
    std::fputs(summary_json(result.summary, true).c_str(), stdout);
    interrupted_exit();
    return;
  }
  const std::string what = o.control.controller == "validation" ? "validation gait"
                           : policy.policy ? o.control.gait.gait + " gait (CPG, policy " + policy.path + ")"
                                  : o.control.gait.gait + " gait (CPG, fixed mu and lags)";
  std::printf("%s, %s gravity, %s, %.1f s at %.0f Hz\n", what.c_str(), o.control.gravity.c_str(),
              describe_world(o.world).c_str(), spec.duration_s, spec.control.rate_hz);
  std::fputs(summary_text(result.summary).c_str(), stdout);
  std::string logs;
  if (result.summary.bus) {
    for (const auto& b : result.summary.bus->buses) logs += ", " + b.name + ".log";
  }
  std::printf("  wrote %s/{summary.json, timing.json, trace.csv%s%s}\n", dir.string().c_str(),
              o.no_plots ? "" : ", {cg, footfall, tracking}.{png, svg}", logs.c_str());
  interrupted_exit();
}

}  // namespace

namespace {

void add_walk_options(CLI::App* cmd, const std::shared_ptr<WalkOptions>& o) {
  add_controller_options(*cmd, o->control);
  add_gait_options(*cmd, o->control.gait, "seed of everything random (terrain, sensor noise)");
  add_world_options(*cmd, o->world);
  cmd->add_option("--foot", o->foot, "hemisphere (one 8 mm sphere) or cross (five 2 mm spheres)")->capture_default_str();
  cmd->add_option("--mode", o->mode, "lock-step (the plant waits for each tick's commands: reproducible, as fast as the machine "
                  "allows) or real-time (paced by the wall clock; deadline misses and command latency are measured)")
      ->capture_default_str();
  cmd->add_option("--stepper", o->stepper, "world (dWorldStep, the reference) or quick (dWorldQuickStep: 1.7x faster, measured wrong for this robot)")
      ->capture_default_str();
  cmd->add_option("--substeps", o->substeps, "physics steps per control tick, 1..20")->capture_default_str();
  cmd->add_flag("--sensor-noise", o->sensor_noise,
                "read the robot through realistic sensors: IMU noise, 12-bit encoders, torque and force noise");
  cmd->add_option("--out", o->out, "output directory DIR (created if missing)")->capture_default_str();
  cmd->add_flag("--json", o->json, "print the summary as JSON (with timing) instead of text");
  cmd->add_flag("--timing", o->timing, "also put wall time and real-time factor in summary.json (then not byte-reproducible)");
  cmd->add_flag("--no-plots", o->no_plots, "skip the PNGs");
  cmd->add_option("--faults", o->faults,
                  "inject bus faults (lock-step: by the virtual bus, or by the proxy of --firmware-can), KEY=VALUE,...: loss=P, burst=P with burst-frames=N, delay=MS, "
                  "jitter=MS, duplicate=P, reorder=P, corrupt=P with corrupt-bits=N (1-8, default 2), bus-off=BUS@FROM+FOR, "
                  "babble=BUS@FROM+FOR, servo-stop=LEG@FROM+FOR (seconds), seed=N; e.g. loss=0.05,seed=3");
  cmd->add_option("--firmware-can", o->firmware_can,
                  "put the firmware on buses of its own (socketcan:IFACE or virtual:NAME, served here if virtual) behind a proxy "
                  "node that carries every frame to the plant's --can buses and injects --faults there: faults on SocketCAN "
                  "(e.g. --can socketcan:vcan3 --firmware-can socketcan:vcan0); lock-step only");
  const core::MotionConfig bounds;
  char within[160];
  std::snprintf(within, sizeof within, "within the firmware's bounds, %g..%g m/s and +-%g rad/s on earth, Froude-scaled under other gravities",
                bounds.vx_min_mps, bounds.vx_max_mps, bounds.wz_max_rad_s);
  cmd->add_option("--command", o->command,
                  "a host on the bus commands VX,WZ for the whole walk: forward speed [m/s] along the heading and yaw rate "
                  "[rad/s], e.g. 0.2,0.3 (" + std::string(within) + "; a negative value as --command=-0.1,0)");
  cmd->add_option("--commands", o->commands,
                  "a host on the bus plays FILE.csv: header t_s,vx_mps,wz_radps[,mode], one row per command from t_s on; "
                  "mode: walk (default), stand, sit, idle, safe, silent (the host sends nothing) or estop. summary.json's "
                  "command_tracking has each row's RMS error");
  cmd->add_option("--mission", o->mission,
                  "a host on the bus follows waypoints (FILE: x_m,y_m per line, metres from the start, x ahead) by pure pursuit "
                  "and stands at the last; summary.json's mission has the path error and the waypoints reached");
  cmd->add_option("--lcm-live", o->lcm_live,
                  "also send the telemetry live as it is made, to an LCM URL on this host only: udpm://ADDR:PORT?ttl=0 "
                  "(e.g. udpm://239.255.76.67:7667?ttl=0; lcm-spy shows it)");
  cmd->callback([o] { run(*o); });
}

}  // namespace

void add_walk_command(CLI::App& app) {
  auto o = std::make_shared<WalkOptions>();
  CLI::App* cmd = app.add_subcommand(
      "walk",
      "Walk the simulated robot: the firmware (the same runner as the MCU image's) and the ODE\n"
      "plant as nodes on CAN buses, every frame encoded, E2E-protected and decoded; by default\n"
      "on the local bus (in this process, the firmware's node run by the walk's thread),\n"
      "lock-stepped at the control rate (1 kHz). The tripod walks with the shipped trained policy unless --policy\n"
      "none. Writes DIR/summary.json, DIR/trace.csv, DIR/telemetry.lcmlog (LCM: trunk, joints,\n"
      "torques, CPG, policy actions, reward terms, bus statistics; lcm-logplayer and lcm-spy read\n"
      "it; `boogie plot DIR` draws it), a candump log per bus and plots of the CG path, the\n"
      "footfall pattern and leg 1's joint tracking.");
  add_bus_options(*cmd, o->bus_options,
                  "or local (the buses inside this process, the firmware's node run by the walk's own thread; lock-step, no faults). "
                  "Default: local, or a virtual bus served here (the firmware in its own thread) for --mode real-time, --faults "
                  "or --firmware-can");
  add_firmware_policy_option(*cmd, o->policy);
  add_walk_options(cmd, o);
}

void add_sim_command(CLI::App& app) {
  auto o = std::make_shared<WalkOptions>();
  o->sim = true;
  o->out = "out/sim";
  CLI::App* cmd = app.add_subcommand(
      "sim",
      "Run the simulator alone: the ODE plant with its servo, IMU and foot-sensor nodes on the CAN\n"
      "buses, and the time master's SYNC every tick. The firmware is another process: start\n"
      "`boogie fw` with the same --can and --topology (either first; a virtual bus is served\n"
      "here). The first tick waits for the firmware's heartbeat on every bus. The controller\n"
      "options and --policy only place the robot in the pose that firmware starts from: give\n"
      "`boogie fw` the same. Writes what `boogie walk` writes; the firmware's targets are not on the wire (NaN in\n"
      "trace.csv) and its counters are in its own report.");
  add_bus_options(*cmd, o->bus_options, "default: socketcan:vcan0 where it exists, else virtual:boogie");
  cmd->add_option("--wait-firmware", o->wait_firmware_s, "how long the first tick waits for the firmware [s]")->capture_default_str();
  add_firmware_policy_option(*cmd, o->policy, "the policy `boogie fw` runs (it only places the robot as that firmware starts): ");
  add_walk_options(cmd, o);
}

}  // namespace boogie::cli
