#include "walk_command.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "boogie/io/atomic_file.hpp"
#include "boogie/walk/walk.hpp"
#include "gnuplot.hpp"
#include "options.hpp"
#include "walk_output.hpp"
#include "boogie/bus/port.hpp"
#include "boogie/bus/topology.hpp"

namespace boogie::cli {

namespace {

struct WalkOptions {
  GaitOptions gait;
  std::string controller = "cpg";
  std::string gravity = "earth";
  std::string terrain = "flat";
  std::string foot = "hemisphere";
  std::string stepper = "world";
  int substeps = 1;
  std::string out = "out/walk";
  bool json = false;
  bool sensor_noise = false;
  bool timing = false;
  bool no_plots = false;
  std::string bus = "can";
  std::string can;  ///< empty: socketcan:vcan0 where it exists, else a virtual bus of this process
  std::string topology = "default";
  std::string mode = "lock-step";
};

walk::WalkSpec to_spec(const WalkOptions& o) {
  const GaitChoice choice = resolve(o.gait);
  walk::WalkSpec spec;
  spec.gait = choice.gait;
  spec.control = choice.config;
  if (o.controller == "validation") spec.controller = walk::ControllerKind::kValidation;
  else if (o.controller != "cpg") throw std::runtime_error("unknown controller '" + o.controller + "' (cpg or validation)");
  if (!plant::parse_gravity(o.gravity, spec.plant.gravity_mps2)) {
    throw std::runtime_error("unknown gravity '" + o.gravity + "' (earth, mars, moon, or m/s^2 in (0, 100])");
  }
  // The default preset is tuned on earth and scaled to the world it walks in; the thesis preset
  // keeps the thesis' numbers everywhere.
  if (o.gait.preset == "default") {
    spec.control = core::for_gravity(spec.control, spec.plant.gravity_mps2);
    if (const auto err = core::validate(spec.control); err != core::ConfigError::kOk) {
      throw std::runtime_error("gravity " + o.gravity + " m/s^2 scales the default controller out of range (" +
                               core::config_error_field(err) + "); --preset thesis runs unscaled");
    }
  }
  spec.plant.terrain.seed = o.gait.seed;
  if (!plant::parse_terrain(o.terrain, spec.plant.terrain)) {
    throw std::runtime_error("unknown terrain '" + o.terrain + "' (flat, rough or slope:DEG with |DEG| <= 30)");
  }
  if (o.foot == "cross") spec.plant.foot = plant::FootShape::kCross;
  else if (o.foot != "hemisphere") throw std::runtime_error("unknown foot '" + o.foot + "' (hemisphere or cross)");
  if (o.stepper == "quick") spec.plant.stepper = plant::Stepper::kQuickStep;
  else if (o.stepper != "world") throw std::runtime_error("unknown stepper '" + o.stepper + "' (world or quick)");
  if (o.substeps < 1 || o.substeps > 20) throw std::runtime_error("substeps must be in 1..20, got " + std::to_string(o.substeps));
  require_valid(spec.control);
  if (o.sensor_noise) spec.sensors = plant::SensorConfig::realistic(o.gait.seed);
  spec.mu = choice.mu;
  spec.theta_hk_rad = choice.theta_hk_rad;
  spec.duration_s = choice.duration_s;
  spec.substeps = o.substeps;
  if (o.bus == "can") {
    spec.bus.path = walk::BusPath::kBus;
  } else if (o.bus != "inproc") {
    throw std::runtime_error("unknown --bus '" + o.bus + "' (can or inproc)");
  }
  if (o.mode == "real-time") {
    if (o.bus != "can") throw std::runtime_error("--mode real-time needs --bus can");
    spec.bus.real_time = true;
  } else if (o.mode != "lock-step") {
    throw std::runtime_error("unknown --mode '" + o.mode + "' (lock-step or real-time)");
  }
  spec.bus.topology = bus::load_topology(o.topology);
  bus::validate(spec.bus.topology);
  if (!o.can.empty()) {
    if (o.can.rfind("socketcan:", 0) != 0 && o.can.rfind("virtual:", 0) != 0) {
      throw std::runtime_error("bad --can '" + o.can + "': expected socketcan:IFACE or virtual:NAME");
    }
    spec.bus.can_url = o.can;
  } else if (bus::default_can_url().rfind("socketcan:", 0) == 0) {
    spec.bus.can_url = bus::default_can_url();
  }
  return spec;
}

/// The output directory, created if missing; a clear error if it cannot be.
std::filesystem::path prepare_out(const std::string& out) {
  if (out.empty()) throw std::runtime_error("--out must name a directory");
  const std::filesystem::path dir(out);
  std::error_code ec;
  if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec)) {
    throw std::runtime_error("--out '" + out + "' exists and is not a directory");
  }
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create --out '" + out + "': " + ec.message());
  return dir;
}

void run(const WalkOptions& o) {
  const walk::WalkSpec spec = to_spec(o);  // every option checked before anything is written
  const std::filesystem::path dir = prepare_out(o.out);
  // Open every output first: an unwritable directory fails here, before the simulation.
  io::AtomicFile summary(dir / "summary.json");
  io::AtomicFile timing(dir / "timing.json");
  io::AtomicFile csv(dir / "trace.csv");
  std::unique_ptr<io::AtomicFile> cg, footfall, tracking;
  if (!o.no_plots) {
    cg = std::make_unique<io::AtomicFile>(dir / "cg.png");
    footfall = std::make_unique<io::AtomicFile>(dir / "footfall.png");
    tracking = std::make_unique<io::AtomicFile>(dir / "tracking.png");
  }

  const bool tty = !o.json && ::isatty(::fileno(stderr));
  const auto progress = [&](double f) {
    if (tty) std::fprintf(stderr, "\r  simulating... %3.0f%%", 100.0 * f);
  };
  walk::WalkSpec run_spec = spec;
  if (run_spec.bus.path == walk::BusPath::kBus) run_spec.bus.log_dir = dir.string();  // candump logs, one per bus
  const walk::WalkResult result = walk::run_walk(run_spec, progress);
  if (tty) std::fprintf(stderr, "\r%30s\r", "");

  csv.write(trace_csv(result));
  csv.commit();
  summary.write(summary_json(result.summary, o.timing));
  summary.commit();
  char t[160];
  std::snprintf(t, sizeof t, "{\n  \"sim_time_s\": %.9g,\n  \"wall_time_s\": %.9g,\n  \"real_time_factor\": %.9g\n}\n",
                result.summary.sim_time_s, result.summary.wall_time_s, result.summary.real_time_factor);
  timing.write(t);
  timing.commit();
  if (!o.no_plots) {
    for (auto* f : {cg.get(), footfall.get(), tracking.get()}) f->release_handle();
    const std::string title = o.controller == "validation" ? std::string("validation gait") : o.gait.gait + " gait";
    run_gnuplot(walk_plot_script((dir / "trace.csv").string(), cg->temp_path().string(), footfall->temp_path().string(),
                                 tracking->temp_path().string(), title + ", g = " + o.gravity + ", " + o.terrain));
    for (auto* f : {cg.get(), footfall.get(), tracking.get()}) f->commit();
  }

  if (o.json) {
    std::fputs(summary_json(result.summary, true).c_str(), stdout);
    return;
  }
  std::printf("%s, %s gravity, %s terrain, %.1f s at %.0f Hz\n",
              o.controller == "validation" ? "validation gait" : (o.gait.gait + " gait (CPG)").c_str(), o.gravity.c_str(),
              o.terrain.c_str(), spec.duration_s, spec.control.rate_hz);
  std::fputs(summary_text(result.summary).c_str(), stdout);
  std::string logs;
  if (result.summary.bus) {
    for (const auto& b : result.summary.bus->buses) logs += ", " + b.name + ".log";
  }
  std::printf("  wrote %s/{summary.json, timing.json, trace.csv%s%s}\n", dir.string().c_str(),
              o.no_plots ? "" : ", cg.png, footfall.png, tracking.png", logs.c_str());
}

}  // namespace

void add_walk_command(CLI::App& app) {
  auto o = std::make_shared<WalkOptions>();
  CLI::App* cmd = app.add_subcommand(
      "walk",
      "Walk the simulated robot: the firmware core drives the ODE plant in one process,\n"
      "lock-stepped at the control rate (1 kHz). Writes DIR/summary.json, DIR/trace.csv and\n"
      "plots of the CG path, the footfall pattern and leg 1's joint tracking.");
  cmd->add_option("--controller", o->controller, "cpg (the two-layer CPG) or validation (the thesis' scripted tripod, 5.3)")
      ->capture_default_str();
  add_gait_options(*cmd, o->gait, "seed of everything random (terrain, sensor noise)");
  cmd->add_option("--gravity", o->gravity, "earth (9.80665), mars (3.721), moon (1.62) or a value in m/s^2; the default preset is scaled to it "
                  "by dynamic similarity (rates x sqrt(g/9.80665), Kp x g/9.80665)")
      ->capture_default_str();
  cmd->add_option("--terrain", o->terrain, "flat, rough (seeded bumps) or slope:DEG (uphill along +x)")->capture_default_str();
  cmd->add_option("--foot", o->foot, "hemisphere (one 8 mm sphere) or cross (five 2 mm spheres)")->capture_default_str();
  cmd->add_option("--bus", o->bus, "can: firmware and plant as two bus nodes, lock-stepped (the firmware in its own thread); "
                  "inproc: the direct call, with the same quantisation")
      ->capture_default_str();
  cmd->add_option("--can", o->can, "socketcan:IFACE (IFACE, IFACE+1, ... for several buses) or virtual:NAME (served here); "
                  "default: socketcan:vcan0 where it exists, else a virtual bus");
  cmd->add_option("--mode", o->mode, "lock-step (the plant waits for each tick's commands: reproducible, as fast as the machine "
                  "allows) or real-time (paced by the wall clock; deadline misses and command latency are measured)")
      ->capture_default_str();
  cmd->add_option("--topology", o->topology, "bus topology: default (3 CAN FD buses), classic-per-leg, or a JSON file")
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
  cmd->callback([o] { run(*o); });
}

}  // namespace boogie::cli
