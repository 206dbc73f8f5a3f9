#include "boogie/host/command.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace boogie::host {

namespace {

constexpr double kPi = robot::kPi;

struct ActionName {
  Action action;
  const char* name;
};
constexpr ActionName kActions[] = {{Action::kIdle, "idle"}, {Action::kStand, "stand"}, {Action::kWalk, "walk"}, {Action::kSit, "sit"},
                                   {Action::kSafe, "safe"}, {Action::kSilent, "silent"}, {Action::kEStop, "estop"}};

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string field;
  while (std::getline(ss, field, ',')) out.push_back(trim(field));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

/// A finite number, or nullopt.
std::optional<double> number(const std::string& s) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || s.empty() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string format(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

/// Empty when vx and wz are within the bounds, else what is wrong.
std::string out_of_bounds(double vx, double wz, const CommandBounds& b) {
  if (vx < b.vx_min_mps - 1e-12 || vx > b.vx_max_mps + 1e-12) {
    return "vx " + format(vx) + " m/s is outside [" + format(b.vx_min_mps) + ", " + format(b.vx_max_mps) + "]";
  }
  if (std::abs(wz) > b.wz_max_rad_s + 1e-12) return "wz " + format(wz) + " rad/s is outside ±" + format(b.wz_max_rad_s);
  return "";
}

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot be read");
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

double wrap(double a) { return std::remainder(a, 2.0 * kPi); }

}  // namespace

std::optional<Action> parse_action(const std::string& name) {
  for (const ActionName& a : kActions) {
    if (name == a.name) return a.action;
  }
  return std::nullopt;
}

const char* action_name(Action a) {
  for (const ActionName& n : kActions) {
    if (n.action == a) return n.name;
  }
  return "?";
}

std::optional<can::HostModeKind> mode_of(Action a) {
  switch (a) {
    case Action::kIdle: return can::HostModeKind::kIdle;
    case Action::kStand: return can::HostModeKind::kStand;
    case Action::kWalk: return can::HostModeKind::kWalk;
    case Action::kSit: return can::HostModeKind::kSit;
    case Action::kSafe: return can::HostModeKind::kSafe;
    case Action::kSilent:
    case Action::kEStop: return std::nullopt;
  }
  return std::nullopt;
}

HostCommand parse_command(const std::string& text, const CommandBounds& bounds) {
  const std::vector<std::string> f = split(text);
  const auto vx = f.size() == 2 ? number(f[0]) : std::nullopt;
  const auto wz = f.size() == 2 ? number(f[1]) : std::nullopt;
  if (!vx || !wz) throw std::invalid_argument("--command '" + text + "': expected VX,WZ (m/s, rad/s), e.g. 0.2,0.3");
  const std::string bad = out_of_bounds(*vx, *wz, bounds);
  if (!bad.empty()) throw std::invalid_argument("--command '" + text + "': " + bad);
  return {Action::kWalk, core::Gait::kTripod, *vx, *wz};
}

std::vector<Segment> read_script(const std::string& path, const CommandBounds& bounds) {
  const std::vector<std::string> lines = lines_of(path);
  std::vector<Segment> script;
  bool header = false;
  bool has_mode = false;
  for (std::size_t n = 0; n < lines.size(); ++n) {
    const std::string line = trim(lines[n]);
    if (line.empty() || line[0] == '#') continue;
    const std::string where = path + ":" + std::to_string(n + 1) + ": ";
    const std::vector<std::string> f = split(line);
    if (!header) {
      const bool three = f.size() == 3 && f[0] == "t_s" && f[1] == "vx_mps" && f[2] == "wz_radps";
      const bool four = f.size() == 4 && f[0] == "t_s" && f[1] == "vx_mps" && f[2] == "wz_radps" && f[3] == "mode";
      if (!three && !four) throw std::invalid_argument(where + "expected the header t_s,vx_mps,wz_radps (and optionally ,mode)");
      header = true;
      has_mode = four;
      continue;
    }
    if (f.size() != (has_mode ? 4U : 3U)) {
      throw std::invalid_argument(where + "expected " + std::string(has_mode ? "4" : "3") + " fields, got " + std::to_string(f.size()));
    }
    Segment s;
    const auto t = number(f[0]);
    const auto vx = number(f[1]);
    const auto wz = number(f[2]);
    if (!t || !vx || !wz) throw std::invalid_argument(where + "'" + line + "' is not three numbers");
    if (*t < 0.0 || (!script.empty() && *t <= script.back().t_s)) {
      throw std::invalid_argument(where + "t_s " + f[0] + " must be >= 0 and later than the row before");
    }
    if (script.empty() && *t != 0.0) throw std::invalid_argument(where + "the first row must start at t_s 0");
    const std::string bad = out_of_bounds(*vx, *wz, bounds);
    if (!bad.empty()) throw std::invalid_argument(where + bad);
    s.t_s = *t;
    s.command = {Action::kWalk, core::Gait::kTripod, *vx, *wz};
    if (has_mode) {
      const auto a = parse_action(f[3]);
      if (!a) throw std::invalid_argument(where + "unknown mode '" + f[3] + "' (idle, stand, walk, sit, safe, silent, estop)");
      s.command.action = *a;
    }
    script.push_back(s);
  }
  if (!header) throw std::invalid_argument(path + ": empty (expected the header t_s,vx_mps,wz_radps)");
  if (script.empty()) throw std::invalid_argument(path + ": no command rows after the header");
  return script;
}

std::vector<std::pair<double, double>> read_waypoints(const std::string& path) {
  const std::vector<std::string> lines = lines_of(path);
  std::vector<std::pair<double, double>> points;
  bool first = true;
  for (std::size_t n = 0; n < lines.size(); ++n) {
    const std::string line = trim(lines[n]);
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> f = split(line);
    const bool was_first = first;
    first = false;
    if (was_first && f.size() == 2 && f[0] == "x_m" && f[1] == "y_m") continue;
    const auto x = f.size() == 2 ? number(f[0]) : std::nullopt;
    const auto y = f.size() == 2 ? number(f[1]) : std::nullopt;
    if (!x || !y) throw std::invalid_argument(path + ":" + std::to_string(n + 1) + ": expected x_m,y_m (two numbers), got '" + line + "'");
    if (std::abs(*x) > 1000.0 || std::abs(*y) > 1000.0) {
      throw std::invalid_argument(path + ":" + std::to_string(n + 1) + ": a waypoint beyond 1 km of the start");
    }
    points.emplace_back(*x, *y);
  }
  if (points.empty()) throw std::invalid_argument(path + ": no waypoints (expected lines x_m,y_m)");
  return points;
}

PathFollower::PathFollower(std::vector<std::pair<double, double>> waypoints, const FollowerConfig& config) : config_(config) {
  waypoints_.emplace_back(0.0, 0.0);
  waypoints_.insert(waypoints_.end(), waypoints.begin(), waypoints.end());
}

HostCommand PathFollower::command(const Pose2& p) {
  HostCommand c{Action::kWalk, core::Gait::kTripod, 0.0, 0.0};
  while (next_ < waypoints_.size() && std::hypot(waypoints_[next_].first - p.x_m, waypoints_[next_].second - p.y_m) < config_.reach_m) ++next_;
  if (done()) return c;  // stands at the end
  // The goal: the point on the segment towards the waypoint sought one lookahead from the robot's
  // projection on it (the waypoint itself when nearer).
  const auto [ax, ay] = waypoints_[next_ - 1];
  const auto [bx, by] = waypoints_[next_];
  const double sx = bx - ax;
  const double sy = by - ay;
  const double len = std::hypot(sx, sy);
  double gx = bx;
  double gy = by;
  if (len > 1e-9) {
    const double along = std::clamp(((p.x_m - ax) * sx + (p.y_m - ay) * sy) / len, 0.0, len);
    const double to = std::min(len, along + config_.lookahead_m);
    gx = ax + sx * to / len;
    gy = ay + sy * to / len;
  }
  const double dx = gx - p.x_m;
  const double dy = gy - p.y_m;
  const double ld = std::max(1e-6, std::hypot(dx, dy));
  const double alpha = wrap(std::atan2(dy, dx) - p.yaw_rad);
  const double to_waypoint = std::hypot(bx - p.x_m, by - p.y_m);
  const bool last = next_ + 1 == waypoints_.size();
  if (std::abs(alpha) > config_.turn_in_place_rad) {  // face the path first
    c.wz_rad_s = std::copysign(config_.wz_max_rad_s, alpha);
    return c;
  }
  // Slow down towards the last waypoint (to a tenth of the speed within reach of it).
  const double v = last ? config_.speed_mps * std::clamp(to_waypoint / (3.0 * config_.lookahead_m), 0.1, 1.0) : config_.speed_mps;
  c.vx_mps = v;
  c.wz_rad_s = std::clamp(v * 2.0 * std::sin(alpha) / ld, -config_.wz_max_rad_s, config_.wz_max_rad_s);
  return c;
}

double PathFollower::path_error_m(const Pose2& p) const {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < waypoints_.size(); ++i) {
    const auto [ax, ay] = waypoints_[i - 1];
    const auto [bx, by] = waypoints_[i];
    const double sx = bx - ax;
    const double sy = by - ay;
    const double l2 = sx * sx + sy * sy;
    const double u = l2 > 1e-18 ? std::clamp(((p.x_m - ax) * sx + (p.y_m - ay) * sy) / l2, 0.0, 1.0) : 0.0;
    best = std::min(best, std::hypot(p.x_m - (ax + u * sx), p.y_m - (ay + u * sy)));
  }
  return best;
}

HostDriver::HostDriver(const HostPlan& plan) : plan_(plan) {
  if (plan_.mission) follower_.emplace(*plan_.mission, plan_.follower);
}

HostCommand HostDriver::at(double t_s, const Pose2& pose) {
  HostCommand c;
  if (follower_) {
    c = follower_->command(pose);
  } else {
    while (segment_ + 1 < plan_.script.size() && plan_.script[segment_ + 1].t_s <= t_s + 1e-12) ++segment_;
    if (!plan_.script.empty()) c = plan_.script[segment_].command;
  }
  c.gait = plan_.gait;
  return c;
}

}  // namespace boogie::host
