#include "host_command.hpp"

#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "boogie/bus/port.hpp"
#include "boogie/core/controller.hpp"
#include "boogie/host/host_node.hpp"
#include "options.hpp"
#include "stop_signal.hpp"

namespace boogie::cli {

namespace {

struct HostOptions {
  BusOptions bus_options;
  std::string command;   ///< VX,WZ held
  std::string commands;  ///< a script
  bool keyboard = false;
  std::string gait = "tripod";
  std::string gravity = "earth";
  double wait_bus_s = 10.0;
};

/// The terminal in raw mode (no line buffering, no echo) while the host reads keys; restored on
/// the way out.
class RawTerminal {
 public:
  RawTerminal() {
    if (::isatty(STDIN_FILENO) == 0 || ::tcgetattr(STDIN_FILENO, &saved_) != 0) return;
    termios raw = saved_;
    raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    active_ = ::tcsetattr(STDIN_FILENO, TCSANOW, &raw) == 0;
  }
  ~RawTerminal() {
    if (active_) ::tcsetattr(STDIN_FILENO, TCSANOW, &saved_);
  }
  RawTerminal(const RawTerminal&) = delete;
  RawTerminal& operator=(const RawTerminal&) = delete;

 private:
  termios saved_{};
  bool active_ = false;
};

/// The operator's command from the keyboard: arrows or WASD step vx by 0.05 m/s and ωz by
/// 0.1 rad/s (within the firmware's bounds), space stops, i/t/g/x ask for idle/stand/walk/sit,
/// e sends an e-stop, q quits.
struct Keyboard {
  host::HostCommand command{host::Action::kWalk, core::Gait::kTripod, 0.0, 0.0};  // walking, still: the arrows move it
  host::CommandBounds bounds;
  bool quit = false;
  int escape = 0;  ///< where in an arrow key's ESC [ X sequence the input is

  void key(char c) {
    if (escape == 1) {
      escape = c == '[' ? 2 : 0;
      return;
    }
    if (escape == 2) {
      escape = 0;
      c = c == 'A' ? 'w' : c == 'B' ? 's' : c == 'C' ? 'd' : c == 'D' ? 'a' : '\0';
    }
    switch (c) {
      case 27: escape = 1; return;
      case 'w': command.vx_mps += 0.05; break;
      case 's': command.vx_mps -= 0.05; break;
      case 'a': command.wz_rad_s += 0.1; break;
      case 'd': command.wz_rad_s -= 0.1; break;
      case ' ': command.vx_mps = command.wz_rad_s = 0.0; break;
      case 'i': command.action = host::Action::kIdle; break;
      case 't': command.action = host::Action::kStand; break;
      case 'g': command.action = host::Action::kWalk; break;
      case 'x': command.action = host::Action::kSit; break;
      case 'e': command.action = host::Action::kEStop; break;
      case 'q': quit = true; break;
      default: return;
    }
    command.vx_mps = std::clamp(command.vx_mps, bounds.vx_min_mps, bounds.vx_max_mps);
    command.wz_rad_s = std::clamp(command.wz_rad_s, -bounds.wz_max_rad_s, bounds.wz_max_rad_s);
  }
};

/// The host's bus port, retried while the virtual bus is not served yet (the simulator starting).
std::unique_ptr<bus::Port> open_host_port(const std::string& url, bool fd, double wait_s) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  for (;;) {
    try {
      return bus::open_port(url, fd);
    } catch (const bus::NoSuchBus&) {
      if (std::chrono::steady_clock::now() > give_up) throw;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
}

void run(const HostOptions& o) {
  const int sources = (o.command.empty() ? 0 : 1) + (o.commands.empty() ? 0 : 1) + (o.keyboard ? 1 : 0);
  if (sources != 1) throw std::runtime_error("give one of --command, --commands or --keyboard");
  core::Gait gait{};
  if (!core::parse_gait(o.gait, gait)) throw std::runtime_error("unknown gait '" + o.gait + "' (tripod, ripple or wave)");
  // The firmware's bounds under the world's gravity (Froude-scaled, as `boogie fw --gravity` has them).
  const core::MotionConfig m = core::for_gravity(core::ControllerConfig{}, parse_gravity_option(o.gravity)).motion;
  const host::CommandBounds bounds{m.vx_min_mps, m.vx_max_mps, m.wz_max_rad_s};
  host::HostPlan plan;
  plan.gait = gait;
  try {
    if (!o.command.empty()) plan.script.push_back({0.0, host::parse_command(o.command, bounds)});
    if (!o.commands.empty()) plan.script = host::read_script(o.commands, bounds);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  const BusChoice buses = resolve_bus(o.bus_options);
  const std::string url = buses.can_url.empty() ? bus::default_can_url() : buses.can_url;
  const std::vector<std::string> urls = bus::bus_urls(url, buses.topology);
  const std::size_t host_bus = bus::bus_by_id(buses.topology).at(can::kIdHostMotion);
  const auto port = open_host_port(urls.at(host_bus), buses.topology.buses.at(host_bus).kind == bus::BusKind::kFd, o.wait_bus_s);

  Keyboard keyboard;
  keyboard.bounds = bounds;
  keyboard.command.gait = gait;
  std::optional<RawTerminal> raw;
  if (o.keyboard) raw.emplace();
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  std::fprintf(stderr, "boogie host: on %s, %s; waiting for the simulator's SYNC%s\n", urls[host_bus].c_str(),
               o.keyboard ? "the keyboard (arrows or WASD, space stops, i/t/g/x idle/stand/walk/sit, e e-stop, q quits)"
                          : "a script",
               o.keyboard ? "" : " (ends with the simulation)");

  host::HostDriver driver(plan);
  host::HostNode node;
  std::vector<can::Frame> frames;
  const std::atomic<bool>& stop = catch_stop_signals();
  const double rate_hz = buses.topology.rate_hz;
  std::uint64_t ticks = 0, sent = 0;
  std::optional<std::uint8_t> robot_mode;
  host::HostCommand last;
  auto last_status = std::chrono::steady_clock::now();
  bus::Received rx;
  try {
    while (!stop.load() && !keyboard.quit) {
      if (o.keyboard) {
        pollfd in{STDIN_FILENO, POLLIN, 0};
        char c = 0;
        while (::poll(&in, 1, 0) > 0 && ::read(STDIN_FILENO, &c, 1) == 1) keyboard.key(c);
      }
      if (!port->receive(rx, 20)) continue;
      if (rx.frame.id == can::heartbeat_id(can::Node::kFirmware)) {
        can::Heartbeat h;
        if (can::decode(rx.frame, h)) robot_mode = h.flags;
      }
      can::Sync s;
      if (rx.frame.id != can::kIdSync || !can::decode(rx.frame, s)) continue;
      ++ticks;
      last = o.keyboard ? keyboard.command : driver.at(static_cast<double>(s.tick) / rate_hz, {});
      frames.clear();
      node.emit(s.tick, last, frames);
      port->send(frames.data(), frames.size());
      port->flush();
      sent += frames.size();
      const auto now = std::chrono::steady_clock::now();
      if (tty && now - last_status > std::chrono::milliseconds(100)) {
        last_status = now;
        const char* robot = robot_mode && *robot_mode < core::kRobotModeCount ? core::robot_mode_name(static_cast<core::RobotMode>(*robot_mode)) : "?";
        std::fprintf(stderr, "\r  t %7.2f s | host %-6s vx %+.2f m/s wz %+.2f rad/s | robot %-12s", static_cast<double>(s.tick) / rate_hz,
                     host::action_name(last.action), last.vx_mps, last.wz_rad_s, robot);
      }
    }
  } catch (const bus::BusClosed&) {
    // the simulation ended
  }
  if (tty) std::fputc('\n', stderr);
  std::printf("host: %llu ticks, %llu frames sent; last command %s vx %+.3f m/s wz %+.3f rad/s\n", static_cast<unsigned long long>(ticks),
              static_cast<unsigned long long>(sent), host::action_name(last.action), last.vx_mps, last.wz_rad_s);
  if (stop_signal() != 0) throw CLI::RuntimeError(128 + stop_signal());
}

}  // namespace

void add_host_command(CLI::App& app) {
  auto o = std::make_shared<HostOptions>();
  CLI::App* cmd = app.add_subcommand(
      "host",
      "Run the host as its own process: a mission computer or an operator on the CAN bus beside\n"
      "`boogie sim` and `boogie fw`. At each SYNC of the simulator it sends the mode and gait (every\n"
      "100 ms) and the motion command (every 10 ms), E2E-protected, from a script or held command\n"
      "(in simulated time) or from the keyboard, with a one-line status of what it sends and the\n"
      "mode the firmware's heartbeat reports. It ends when the simulation closes the bus, on q, or\n"
      "on SIGINT or SIGTERM.");
  add_bus_options(*cmd, o->bus_options, "default: socketcan:vcan0 where it exists, else virtual:boogie");
  cmd->add_option("--command", o->command, "hold VX,WZ (m/s, rad/s), e.g. 0.2,0.3 (a negative value as --command=-0.1,0)");
  cmd->add_option("--commands", o->commands, "play FILE.csv: header t_s,vx_mps,wz_radps[,mode], as `boogie walk --commands`");
  cmd->add_flag("--keyboard", o->keyboard, "drive from the keyboard: arrows or WASD, space stops, i/t/g/x idle/stand/walk/sit, e e-stop, q quits");
  cmd->add_option("--gait", o->gait, "tripod, ripple or wave")->capture_default_str();
  cmd->add_option("--gravity", o->gravity, "the world's gravity (earth, mars, moon or m/s^2): the command's bounds are Froude-scaled to it")
      ->capture_default_str();
  cmd->add_option("--wait-bus", o->wait_bus_s, "how long to wait for a virtual bus to be served [s]")->capture_default_str();
  cmd->callback([o] { run(*o); });
}

}  // namespace boogie::cli
