#include "options.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "boogie/core/joint_map.hpp"
#include "boogie/plant/plant_config.hpp"
#include "boogie/walk/walk.hpp"

namespace boogie::cli {

void add_gait_options(CLI::App& cmd, GaitOptions& o) {
  cmd.add_option("--gait", o.gait, "tripod, ripple or wave")->capture_default_str();
  cmd.add_option("--preset", o.preset, "controller preset: default, or thesis (every thesis value, identity joint map)")
      ->capture_default_str();
  cmd.add_option("--mu", o.mu, "oscillator amplitude mu [-]")->capture_default_str();
  cmd.add_option("--theta-hk", o.theta_hk_rad,
                 "hip-to-knee lag of every leg [rad]; default: the lag that centres the knee's lift in the swing");
}

void add_gait_options(CLI::App& cmd, GaitOptions& o, const std::string& seed_help) {
  add_gait_options(cmd, o);
  cmd.add_option("--duration", o.duration_s, "simulated time [s], in (0, 3600]")->capture_default_str();
  cmd.add_option("--seed", o.seed, seed_help)->capture_default_str();
}

GaitChoice resolve(const GaitOptions& o) {
  GaitChoice c{};
  if (!core::parse_gait(o.gait, c.gait)) throw std::runtime_error("unknown gait '" + o.gait + "' (tripod, ripple or wave)");
  if (o.preset == "thesis") c.config = core::ControllerConfig::thesis();
  else if (o.preset != "default") throw std::runtime_error("unknown preset '" + o.preset + "' (thesis or default)");
  if (!(o.duration_s > 0.0 && o.duration_s <= 3600.0)) {
    throw std::runtime_error("duration must be in (0, 3600] s, got " + std::to_string(o.duration_s));
  }
  if (!(o.mu >= 0.0 && o.mu <= c.config.mu_max)) {
    throw std::runtime_error("mu must be in [0, " + std::to_string(c.config.mu_max) + "], got " + std::to_string(o.mu));
  }
  c.mu = o.mu;
  c.duration_s = o.duration_s;
  c.theta_hk_rad = o.theta_hk_rad >= 0.0
                       ? o.theta_hk_rad
                       : core::aligned_theta_hk_rad(core::gait_pattern(c.gait).duty_factor, c.config.step.lift_fraction);
  return c;
}

void require_valid(const core::ControllerConfig& config) {
  if (const auto err = core::validate(config); err != core::ConfigError::kOk) {
    throw std::runtime_error(std::string("invalid configuration: ") + core::config_error_field(err));
  }
}

void add_controller_options(CLI::App& cmd, ControlOptions& o) {
  cmd.add_option("--controller", o.controller, "cpg (the two-layer CPG) or validation (the thesis' scripted tripod, 5.3)")
      ->capture_default_str();
  cmd.add_option("--gravity", o.gravity, "earth (9.80665), mars (3.721), moon (1.62) or a value in m/s^2; the default preset is scaled to it "
                 "by dynamic similarity (rates x sqrt(g/9.80665), Kp x g/9.80665)")
      ->capture_default_str();
  add_reflex_option(cmd, o.reflex);
}

void add_reflex_option(CLI::App& cmd, std::string& text) {
  cmd.add_option("--reflex", text,
                 "the knee reflexes: preset (the preset's: on in default, off in thesis), off, on, or from off "
                 "hold:DEG (hold a foot that lands DEG or more above the map's knee), level:PER_S (level the trunk from the IMU at "
                 "this gain), nose-up:1 (level a nose-up pitch too), max:DEG (the most they bend a knee), lift:DEG (an early touchdown "
                 "raises every knee's lift by this, fading over 10 s), early:DEG (a touchdown this far above the map's knee is early), "
                 "comma-separated")
      ->capture_default_str();
}

void apply_reflex_option(const std::string& text, core::ReflexConfig& reflex) {
  if (text == "preset") return;
  const core::ReflexConfig on = core::ControllerConfig{}.reflex;
  if (text == "on") {
    reflex = on;
    return;
  }
  core::ReflexConfig r = core::ReflexConfig::off();
  if (text != "off") {
    std::string_view rest = text;
    while (!rest.empty()) {
      const std::size_t comma = rest.find(',');
      const std::string_view item = rest.substr(0, comma);
      rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
      const std::size_t colon = item.find(':');
      const std::string_view key = item.substr(0, colon);
      const std::optional<double> v = colon == std::string_view::npos ? std::nullopt : parse_number(item.substr(colon + 1));
      if (!v || *v < 0.0) throw std::runtime_error("--reflex '" + text + "': expected off, on, preset or hold:DEG,level:PER_S,nose-up:0|1,max:DEG,lift:DEG,early:DEG with values >= 0");
      if (key == "hold") r.hold_above_rad = *v * robot::kDegToRad;
      else if (key == "level") r.level_gain_per_s = *v;
      else if (key == "max") r.max_knee_rad = *v * robot::kDegToRad;
      else if (key == "nose-up") r.level_nose_up = *v != 0.0;
      else if (key == "lift") r.raise_lift_rad = *v * robot::kDegToRad;
      else if (key == "early") r.early_above_rad = *v * robot::kDegToRad;
      else throw std::runtime_error("--reflex '" + text + "': unknown key '" + std::string(key) + "' (hold, level, nose-up, max, lift, early)");
    }
  }
  core::ControllerConfig check;
  check.reflex = r;
  if (core::validate(check) != core::ConfigError::kOk) {
    char room[16];  // the knee's range above the map's lift: what the raise may add
    std::snprintf(room, sizeof room, "%g", (robot::kKneeRange.max_rad - check.step.knee_lift_rad) / robot::kDegToRad);
    throw std::runtime_error("--reflex '" + text + "': hold and max must be in [0, 30] deg, level in [0, 100] per s, early in (0, 30] deg, lift in [0, " +
                             room + "] deg");
  }
  reflex = r;
}

double parse_gravity_option(const std::string& text) {
  double g = 0.0;
  if (!plant::parse_gravity(text, g)) throw std::runtime_error("unknown gravity '" + text + "' (earth, mars, moon, or m/s^2 in (0, 100])");
  return g;
}

plant::Physics parse_physics_option(const std::string& text) {
  plant::Physics p = plant::Physics::kOde;
  if (!plant::parse_physics(text, p)) throw std::runtime_error("unknown --physics '" + text + "' (ode or mujoco)");
  return p;
}

plant::TerrainConfig parse_terrain_option(const std::string& text, std::uint64_t seed) {
  plant::TerrainConfig t;
  t.seed = seed;
  if (const std::string problem = plant::parse_terrain(text, t); !problem.empty()) throw std::runtime_error(problem);
  return t;
}

std::optional<double> parse_number(std::string_view text) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

void add_world_options(CLI::App& cmd, WorldOptions& o) {
  cmd.add_option("--physics", o.physics,
                 "the engine that steps the robot: ode (dWorldStep, the reference) or mujoco (MuJoCo 2.2, the second opinion and the "
                 "fast one; docs/ARCHITECTURE.md, \"Two physics engines\")")
      ->capture_default_str();
  cmd.add_option("--terrain", o.terrain,
                 "the ground: flat, rough:H (random heights), steps:H (blocks across the path), mixed:H (both, H/2 each), H in metres "
                 "peak to peak; or slope:DEG (uphill along +x, negative downhill)")
      ->capture_default_str();
  cmd.add_option("--servo", o.servo,
                 "the servos: ideal (a torque source, +-10 N.m) or xm540[:VOLTS] (ROBOTIS XM540-W270 at 11.1-14.8 V, 12 if not given: "
                 "torque falling with speed to 0 at 2.93-3.87 rad/s, 0.25 deg backlash)")
      ->capture_default_str();
  cmd.add_option("--latency-ms", o.latency_ms, "command to torque at the joint, the bus and the servo together, 0..50 ms")->capture_default_str();
  cmd.add_option("--strength", o.strength, "the servos' stall torque x this, 0.5..1.5")->capture_default_str();
  cmd.add_option("--payload", o.payload, "a load on the trunk, as a fraction of the robot's mass, 0..2 (0.5: +50 %)")->capture_default_str();
  cmd.add_option("--friction", o.friction, "the ground's Coulomb friction, 0.1..2")->capture_default_str();
  cmd.add_option("--push", o.push, "N@T: shove the trunk sideways with N newtons (+: to the left) for 0.1 s from T s");
}

void apply_world_options(const WorldOptions& o, std::uint64_t seed, plant::PlantConfig& plant) {
  plant.physics = parse_physics_option(o.physics);
  plant.terrain = parse_terrain_option(o.terrain, seed);
  if (o.servo == "xm540" || o.servo.rfind("xm540:", 0) == 0) {
    const std::optional<double> volts = o.servo.size() > 5 ? parse_number(std::string_view(o.servo).substr(6)) : 12.0;
    if (!volts || !(*volts >= 11.1 && *volts <= 14.8)) throw std::runtime_error("--servo '" + o.servo + "': the voltage must be a number in [11.1, 14.8]");
    plant.servo.use_xm540(*volts);
  } else if (o.servo != "ideal") {
    throw std::runtime_error("unknown --servo '" + o.servo + "' (ideal or xm540[:VOLTS])");
  }
  if (!(o.latency_ms >= 0.0 && o.latency_ms <= 1e3 * plant::ServoConfig::kMaxLatency_s)) throw std::runtime_error("--latency-ms must be in [0, 50]");
  plant.servo.latency_s = o.latency_ms * 1e-3;
  if (!(o.strength >= 0.5 && o.strength <= 1.5)) throw std::runtime_error("--strength must be in [0.5, 1.5]");
  plant.servo.strength = o.strength;
  if (!(o.payload >= 0.0 && o.payload <= 2.0)) throw std::runtime_error("--payload must be in [0, 2] (a fraction of the robot's mass)");
  plant.payload_fraction = o.payload;
  if (!(o.friction >= 0.1 && o.friction <= 2.0)) throw std::runtime_error("--friction must be in [0.1, 2]");
  plant.contact.friction = o.friction;
  if (!o.push.empty()) {
    const std::size_t at = o.push.find('@');
    const std::optional<double> n = parse_number(std::string_view(o.push).substr(0, at));
    const std::optional<double> t = at == std::string::npos ? std::nullopt : parse_number(std::string_view(o.push).substr(at + 1));
    if (!n || !t || !(std::abs(*n) <= 1000.0) || !(*t >= 0.0 && *t <= 3600.0)) {
      throw std::runtime_error("--push '" + o.push + "': expected N@T, newtons within +-1000 and seconds in [0, 3600]");
    }
    plant::Push p;
    p.force_y_N = *n;
    p.t_s = *t;
    plant.pushes.push_back(p);
  }
}

std::string describe_world(const WorldOptions& o) {
  std::string out = o.terrain;
  char b[64];
  if (o.servo != "ideal") out += ", servos " + o.servo;
  if (o.latency_ms > 0.0) std::snprintf(b, sizeof b, ", latency %g ms", o.latency_ms), out += b;
  if (o.strength != 1.0) std::snprintf(b, sizeof b, ", strength x%g", o.strength), out += b;
  if (o.payload > 0.0) std::snprintf(b, sizeof b, ", payload %g %%", 100.0 * o.payload), out += b;
  if (o.friction != plant::ContactConfig{}.friction) std::snprintf(b, sizeof b, ", friction %g", o.friction), out += b;
  if (!o.push.empty()) out += ", push " + o.push;
  if (o.physics != "ode") out += ", " + o.physics;
  return out;
}

core::ControllerConfig controller_for_gravity(const std::string& preset, core::ControllerConfig config, double gravity_mps2,
                                              const std::string& gravity_text) {
  // The default preset is tuned on earth and scaled to the world it walks in; the thesis preset
  // keeps the thesis' numbers everywhere.
  if (preset == "default") {
    config = core::for_gravity(config, gravity_mps2);
    if (const auto err = core::validate(config); err != core::ConfigError::kOk) {
      throw std::runtime_error("gravity " + gravity_text + " m/s^2 scales the default controller out of range (" +
                               core::config_error_field(err) + "); --preset thesis runs unscaled");
    }
  }
  require_valid(config);
  return config;
}

ControlChoice resolve_control(const ControlOptions& o) {
  const GaitChoice choice = resolve(o.gait);
  ControlChoice c{};
  c.spec.gait = choice.gait;
  c.spec.control = choice.config;
  if (o.controller == "validation") c.spec.controller = fw::ControllerKind::kValidation;
  else if (o.controller != "cpg") throw std::runtime_error("unknown controller '" + o.controller + "' (cpg or validation)");
  c.gravity_mps2 = parse_gravity_option(o.gravity);
  apply_reflex_option(o.reflex, c.spec.control.reflex);
  c.spec.control = controller_for_gravity(o.gait.preset, c.spec.control, c.gravity_mps2, o.gravity);
  c.spec.mu = choice.mu;
  c.spec.theta_hk_rad = choice.theta_hk_rad;
  c.duration_s = choice.duration_s;
  return c;
}

void add_bus_options(CLI::App& cmd, BusOptions& o, const std::string& can_help) {
  cmd.add_option("--can", o.can, "socketcan:IFACE (IFACE, IFACE+1, ... for several buses) or virtual:NAME (buses NAME-<bus>); " + can_help);
  cmd.add_option("--topology", o.topology, "bus topology: default (3 CAN FD buses), classic-per-leg, or a JSON file")
      ->capture_default_str();
}

void check_can_url(const std::string& option, const std::string& url) {
  if (url.rfind("socketcan:", 0) != 0 && url.rfind("virtual:", 0) != 0) {
    throw std::runtime_error("bad " + option + " '" + url + "': expected socketcan:IFACE or virtual:NAME");
  }
}

BusChoice resolve_bus(const BusOptions& o, bool local_allowed) {
  BusChoice c;
  c.topology = bus::load_topology(o.topology);
  bus::validate(c.topology);
  if (!o.can.empty() && !(local_allowed && o.can == walk::kLocalBusUrl)) check_can_url("--can", o.can);
  c.can_url = o.can;
  return c;
}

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

}  // namespace boogie::cli
