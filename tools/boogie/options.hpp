// The options the commands share, registered once and checked once: the gait's (`cpg`, `walk`,
// `sim`, `fw`), the controller's with gravity (`walk`, `sim`, `fw`) and the bus's (`walk`, `sim`,
// `fw`). An option turns into its value or a std::runtime_error with a one-line message naming
// the option and what it accepts.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

#include "boogie/bus/topology.hpp"
#include "boogie/core/controller.hpp"
#include "boogie/fw/control.hpp"
#include "boogie/plant/plant_config.hpp"

namespace boogie::cli {

struct GaitOptions {
  std::string gait = "tripod";
  std::string preset = "default";
  double mu = 1.0;
  double theta_hk_rad = -1.0;  ///< < 0: the lag that centres the knee's lift in the swing
  double duration_s = 10.0;
  std::uint64_t seed = 1;
};

/// Registers --gait, --preset, --mu and --theta-hk on `cmd`, and (with `seed_help`) --duration
/// and --seed.
void add_gait_options(CLI::App& cmd, GaitOptions& options, const std::string& seed_help);
void add_gait_options(CLI::App& cmd, GaitOptions& options);

struct GaitChoice {
  core::Gait gait;
  core::ControllerConfig config;  ///< the preset
  double mu;
  double theta_hk_rad;            ///< given, or aligned with the gait and the preset's step
  double duration_s;
};

/// Checks the gait, preset, duration (0, 3600] s and μ in [0, mu_max].
GaitChoice resolve(const GaitOptions& options);

/// core::validate(), as an error naming the field.
void require_valid(const core::ControllerConfig& config);

/// A finite number that is the whole text ("0.5", "-1e-3"), or nullopt.
std::optional<double> parse_number(std::string_view text);

/// "earth", "mars", "moon" or m/s² (plant::parse_gravity), or an error naming the option.
double parse_gravity_option(const std::string& text);
/// "ode" or "mujoco" (plant::parse_physics), or an error naming the option.
plant::Physics parse_physics_option(const std::string& text);
/// plant::parse_terrain's spec, its ground drawn from `seed`, or the problem in one line.
plant::TerrainConfig parse_terrain_option(const std::string& text, std::uint64_t seed);

/// The world beyond gravity, as `walk`, `sim` and `eval` take it: the ground, the servos, a load
/// on the trunk, the ground's grip, a shove.
struct WorldOptions {
  std::string physics = "ode";  ///< the engine that steps the robot (plant::Physics)
  std::string terrain = "flat";
  std::string servo = "ideal";  ///< ideal, or xm540[:VOLTS] (plant::ServoConfig::xm540; 12 V if not given)
  double latency_ms = 0.0;      ///< command to torque, bus and servo together
  double strength = 1.0;        ///< the servos' stall torque × this
  double payload = 0.0;         ///< a load on the trunk, a fraction of the robot's mass
  double friction = plant::ContactConfig{}.friction;
  std::string push;             ///< "N@T": a sideways shove of N newtons (+y: to the left) for 0.1 s at T seconds
};

/// Registers --physics, --terrain, --servo, --latency-ms, --strength, --payload, --friction and --push.
void add_world_options(CLI::App& cmd, WorldOptions& options);
/// The options on `plant` (the terrain drawn from `seed`), or an error naming the option.
void apply_world_options(const WorldOptions& options, std::uint64_t seed, plant::PlantConfig& plant);
/// The terrain and whatever differs from an ideal world in ODE, as one line ("flat", "rough:0.02, servos xm540:12, payload 50 %, mujoco").
std::string describe_world(const WorldOptions& options);
/// The controller of `preset` for a world of `gravity_mps2`: the default preset scaled to it
/// (core::for_gravity), the thesis preset as it is; an error if the result is out of range.
core::ControllerConfig controller_for_gravity(const std::string& preset, core::ControllerConfig config, double gravity_mps2,
                                              const std::string& gravity_text);

/// What the firmware runs: the gait options, the controller and the gravity its gains are scaled to.
struct ControlOptions {
  GaitOptions gait;
  std::string controller = "cpg";
  std::string gravity = "earth";
  std::string reflex = "preset";
};

/// Registers --reflex on `cmd` (into `text`).
void add_reflex_option(CLI::App& cmd, std::string& text);
/// --reflex's spec on `reflex`: "preset" (as it is), "off", "on" (the default preset's), or
/// KEY:VALUE pairs from off, "hold:DEG,level:PER_S,max:DEG"; an error naming the problem.
void apply_reflex_option(const std::string& text, core::ReflexConfig& reflex);

/// Registers --controller, --gravity and --reflex on `cmd` (the gait options are registered apart).
void add_controller_options(CLI::App& cmd, ControlOptions& options);

struct ControlChoice {
  fw::ControlSpec spec;
  double gravity_mps2;
  double duration_s;
};

/// The gait options resolved, the controller known, the gravity parsed, and the default preset
/// scaled to that gravity (the thesis preset is never scaled).
ControlChoice resolve_control(const ControlOptions& options);

/// Which buses, and how to reach them.
struct BusOptions {
  std::string can;  ///< empty: the command's default
  std::string topology = "default";
};

/// Registers --can (with `can_help`, which says the command's default) and --topology.
void add_bus_options(CLI::App& cmd, BusOptions& options, const std::string& can_help);

struct BusChoice {
  std::string can_url;  ///< as given (checked for its scheme), or empty
  bus::Topology topology;
};

/// The topology and the --can URL, checked. `local_allowed`: --can may also be "local"
/// (walk::kLocalBusUrl, `boogie walk`'s in-process bus).
BusChoice resolve_bus(const BusOptions& options, bool local_allowed = false);

/// Throws "bad OPTION 'URL': expected socketcan:IFACE or virtual:NAME" unless `url` has one of
/// those schemes.
void check_can_url(const std::string& option, const std::string& url);

/// --out DIR: the output directory, created if missing; a one-line error if it cannot be.
std::filesystem::path prepare_out(const std::string& out);

}  // namespace boogie::cli
