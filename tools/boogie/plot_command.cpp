#include "plot_command.hpp"

#include <stdlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>

#include "boogie/core/gait.hpp"
#include "boogie/walk/walk.hpp"
#include "boogie/io/atomic_file.hpp"
#include "boogie/telemetry/lcm_decode.hpp"
#include "boogie/telemetry/lcm_log.hpp"
#include "boogie/telemetry/lcm_log_reader.hpp"
#include "boogie_lcm/commands_t.hpp"
#include "boogie_lcm/cpg_state_t.hpp"
#include "boogie_lcm/host_command_t.hpp"
#include "boogie_lcm/joint_states_t.hpp"
#include "boogie_lcm/policy_action_t.hpp"
#include "boogie_lcm/reward_terms_t.hpp"
#include "boogie_lcm/trunk_state_t.hpp"
#include "gnuplot.hpp"

namespace boogie::cli {

namespace {

/// One CSV data file for gnuplot: rows of numbers under a header.
struct Table {
  std::string text;
  std::size_t rows = 0;
  void row(std::initializer_list<double> first, const double* more = nullptr, std::size_t n_more = 0, const double* more2 = nullptr,
           std::size_t n_more2 = 0) {
    char buf[32];
    bool comma = false;
    const auto add = [&](double v) {
      std::snprintf(buf, sizeof buf, comma ? ",%.9g" : "%.9g", v);
      text += buf;
      comma = true;
    };
    for (double v : first) add(v);
    for (std::size_t i = 0; i < n_more; ++i) add(more[i]);
    for (std::size_t i = 0; i < n_more2; ++i) add(more2[i]);
    text += '\n';
    ++rows;
  }
};

/// The log's messages as tables (the columns are listed where each figure uses them).
struct RunData {
  Table trunk;   // t, x y z, roll pitch yaw, contact 1..6
  Table joints;  // t, q 1..18, q_ref 1..18
  Table cpg;     // t, x 1..18, mu, beta
  Table reward;  // t, forward alive lateral height pitch, thesis, shaping, reward
  Table policy;  // t, mu, theta_hk 1..6
  Table host;    // t, vx, wz commanded, vx, wz held by the firmware (NaN: another process)
  bool host_firmware = false;  // the host messages carry the firmware's mode and held command
  Table waypoints;  // x, y in the world: each waypoint a mission sought, in order
  /// The trunk in the plane at each traced tick: t, x, y, yaw (unwrapped).
  struct Planar {
    double t_s, x_m, y_m, yaw_rad;
  };
  std::vector<Planar> planar;
  std::vector<std::pair<double, double>> sought;  // the mission's waypoints from the start, in order
  /// The measured joint angles and the applied torques by time stamp (the power figure's).
  std::map<std::int64_t, std::array<double, robot::kNumJoints>> q_by_utime, tau_by_utime;
  std::vector<std::pair<double, double>> power;  // t [s], Σ|τ·q̇| [W]
  double beta = -1.0;           // the CPG's last duty factor
  bool training_reward = false;  // the reward terms carry the training reward (not NaN)
};

template <class Msg>
bool decode(const telemetry::LcmLogEvent& e, Msg& m) {
  return telemetry::decode_checked(m, e.data, e.datalen) == e.datalen;
}

/// The log's bytes in memory, `name` naming it in the messages.
RunData read_log_bytes(std::string_view log, const std::string& name) {
  telemetry::LcmLogReader reader(log);
  RunData d;
  const auto t_of = [](std::int64_t utime) { return static_cast<double>(utime) * 1e-6; };
  std::size_t events = 0;
  for (const telemetry::LcmLogEvent* e = reader.next(); e != nullptr; e = reader.next()) {
    ++events;
    const std::string& ch = e->channel;
    bool ok = true;
    if (ch == telemetry::kTrunkChannel) {
      boogie_lcm::trunk_state_t m{};
      if ((ok = decode(*e, m))) {
        double c[robot::kNumLegs];
        for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) c[leg] = m.contact[leg];
        d.trunk.row({t_of(m.utime), m.position_m[0], m.position_m[1], m.position_m[2], m.rpy_rad[0], m.rpy_rad[1], m.rpy_rad[2]}, c,
                    robot::kNumLegs);
        const double yaw = d.planar.empty() ? m.rpy_rad[2] : d.planar.back().yaw_rad + std::remainder(m.rpy_rad[2] - d.planar.back().yaw_rad, 2.0 * robot::kPi);
        d.planar.push_back({t_of(m.utime), m.position_m[0], m.position_m[1], yaw});
      }
    } else if (ch == telemetry::kHostChannel) {
      boogie_lcm::host_command_t m{};
      if ((ok = decode(*e, m))) {
        d.host.row({t_of(m.utime), m.vx_mps, m.wz_rad_s, m.held_vx_mps, m.held_wz_rad_s});
        d.host_firmware = d.host_firmware || !m.mode.empty();
        const std::pair<double, double> w{m.waypoint_m[0], m.waypoint_m[1]};
        if (m.seeking != 0 && (d.sought.empty() || d.sought.back() != w)) d.sought.push_back(w);
      }
    } else if (ch == telemetry::kJointsChannel) {
      boogie_lcm::joint_states_t m{};
      if ((ok = decode(*e, m))) {
        d.joints.row({t_of(m.utime)}, m.q_rad, robot::kNumJoints, m.q_ref_rad, robot::kNumJoints);
        std::copy(std::begin(m.q_rad), std::end(m.q_rad), d.q_by_utime[m.utime].begin());
      }
    } else if (ch == telemetry::kCommandsChannel) {
      boogie_lcm::commands_t m{};
      if ((ok = decode(*e, m))) std::copy(std::begin(m.tau_Nm), std::end(m.tau_Nm), d.tau_by_utime[m.utime].begin());
    } else if (ch == telemetry::kCpgChannel) {
      boogie_lcm::cpg_state_t m{};
      if ((ok = decode(*e, m))) {
        const double tail[2] = {m.mu, m.duty_factor};
        d.cpg.row({t_of(m.utime)}, m.x, robot::kNumJoints, tail, 2);
        d.beta = m.duty_factor;
      }
    } else if (ch == telemetry::kRewardChannel) {
      boogie_lcm::reward_terms_t m{};
      if ((ok = decode(*e, m))) {
        d.reward.row({t_of(m.utime), m.forward, m.alive, m.lateral, m.height, m.pitch, m.thesis_reward, m.shaping, m.reward});
        d.training_reward = d.training_reward || std::isfinite(m.reward);
      }
    } else if (ch == telemetry::kPolicyChannel) {
      boogie_lcm::policy_action_t m{};
      if ((ok = decode(*e, m))) d.policy.row({t_of(m.utime), m.mu}, m.theta_hk_rad, robot::kNumLegs);
    }
    if (!ok) throw std::runtime_error(name + ": event " + std::to_string(events) + " on " + ch + " does not decode");
  }
  if (events == 0) throw std::runtime_error(name + " holds no LCM events");
  if (!d.planar.empty()) {
    for (const auto& [x, y] : d.sought) d.waypoints.row({d.planar.front().x_m + x, d.planar.front().y_m + y});
  }
  // The joints' mechanical power at each traced tick with angles and torques: Σ|τ·Δq/Δt| over the
  // tick before (a firmware process logs no measured angles: NaN, no row).
  const std::array<double, robot::kNumJoints>* q_prev = nullptr;
  std::int64_t t_prev = 0;
  for (const auto& [utime, q] : d.q_by_utime) {
    const auto tau = d.tau_by_utime.find(utime);
    if (q_prev != nullptr && tau != d.tau_by_utime.end() && utime > t_prev) {
      const double dt = static_cast<double>(utime - t_prev) * 1e-6;
      double p = 0.0;
      for (std::size_t j = 0; j < robot::kNumJoints; ++j) p += std::abs(tau->second[j] * (q[j] - (*q_prev)[j]) / dt);
      if (std::isfinite(p)) d.power.emplace_back(t_of(utime), p);
    }
    q_prev = &q;
    t_prev = utime;
  }
  d.q_by_utime.clear();
  d.tau_by_utime.clear();
  return d;
}

/// The trunk's speed along its heading and its yaw rate, each the mean over a window of
/// `window_s` centred on the tick (as the command tracking is judged: the sway within a stride
/// does not show), every 10th traced tick: rows of t, vx, ωz.
Table cycle_means(const std::vector<RunData::Planar>& p, double window_s) {
  Table t;
  std::size_t lo = 0;
  std::size_t hi = 0;
  for (std::size_t i = 0; i < p.size(); i += 10) {
    while (lo < i && p[lo].t_s < p[i].t_s - 0.5 * window_s) ++lo;
    while (hi + 1 < p.size() && p[hi + 1].t_s <= p[i].t_s + 0.5 * window_s) ++hi;
    const double dt = p[hi].t_s - p[lo].t_s;
    if (hi < i || dt < 0.9 * window_s) continue;  // the run's first and last half cycles
    const double heading = 0.5 * (p[lo].yaw_rad + p[hi].yaw_rad);
    const double vx = ((p[hi].x_m - p[lo].x_m) * std::cos(heading) + (p[hi].y_m - p[lo].y_m) * std::sin(heading)) / dt;
    t.row({p[i].t_s, vx, (p[hi].yaw_rad - p[lo].yaw_rad) / dt});
  }
  return t;
}

RunData read_log(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path)) throw std::runtime_error("no LCM log " + path.string());
  return read_log_bytes(telemetry::read_log_file(path), path.string());
}

/// A temporary directory for the data files, removed with this object.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "boogie-plot-XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("cannot make a temporary directory in " + tmpl);
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const std::string& name, const std::string& text) const {
    const std::filesystem::path p = path_ / name;
    std::ofstream(p) << text;
    return p.string();
  }

 private:
  std::filesystem::path path_;
};

/// The gait whose duty factor is nearest β.
core::Gait gait_of(double beta) {
  core::Gait best = core::Gait::kTripod;
  for (core::Gait g : core::kAllGaits) {
    if (std::abs(core::gait_pattern(g).duty_factor - beta) < std::abs(core::gait_pattern(best).duty_factor - beta)) best = g;
  }
  return best;
}

std::string col(std::size_t c) { return std::to_string(c); }

struct Figure {
  FigureInfo info;
  int width, height;
  /// Why it cannot be drawn from this run, or empty.
  std::function<std::string()> missing;
  /// The gnuplot commands after the terminal is set.
  std::function<std::string()> body;
};

constexpr const char* kLegNames[] = {"leg 1", "leg 2", "leg 3", "leg 4", "leg 5", "leg 6"};

}  // namespace

const std::vector<FigureInfo>& plot_figures() {
  static const std::vector<FigureInfo> figures{
      {"cpg", "CPG body layer: the six coxa oscillators' outputs, stacked (cf. thesis figs. 3.11-3.13, one per gait)"},
      {"limb", "CPG limb layer of leg 1: coxa, femur and tibia oscillators (cf. thesis fig. 3.15)"},
      {"tracking", "Joint tracking of leg 1: the CPG's target against the measured angle (cf. thesis fig. 5.6)"},
      {"cg", "The trunk's CG in time and in space (cf. thesis fig. 6.2)"},
      {"footfall", "Footfall diagram: when each foot is on the ground"},
      {"reward", "Reward terms of eq. 4.1 per 50 ms step over the episode (cf. thesis fig. 6.3)"},
      {"policy", "The policy's actions: the CPG amplitude and hip-knee lags it set"},
      {"training", "Training: episode reward over the run (cf. thesis fig. 6.1)"},
      {"command", "The host's command against what the robot did: vx and yaw rate (means over a gait cycle), and the XY path with a mission's waypoints"},
      {"power", "Mechanical power at the joints over time: the sum of |torque x joint rate| over the 18 joints"},
  };
  return figures;
}

PlotReport draw_run(const std::filesystem::path& log, const std::filesystem::path& metrics_csv, const std::filesystem::path& out_dir,
                    const std::string& title, const std::vector<std::string>& only) {
  const RunData d = read_log(log);
  const bool have_metrics = !metrics_csv.empty() && std::filesystem::is_regular_file(metrics_csv);
  bool have_eval = false;  // a noise-free score in metrics.csv's 6th column
  bool have_curriculum = false;  // a terrain level above 0 in its 7th
  std::size_t episodes = 0;
  if (have_metrics) {
    std::ifstream in(metrics_csv);
    std::string line;
    std::getline(in, line);  // the header
    while (std::getline(in, line)) {
      ++episodes;
      std::size_t at = 0;
      for (int field = 0; field < 5 && at != std::string::npos; ++field) at = line.find(',', at + (field ? 1 : 0));
      have_eval = have_eval || (at != std::string::npos && at + 1 < line.size() && line[at + 1] != ',');
      // The 7th column: the terrain curriculum's level (from issue 22 on; the wall time follows it).
      const std::size_t level = at == std::string::npos ? at : line.find(',', at + 1);
      have_curriculum = have_curriculum || (level != std::string::npos && std::count(line.begin(), line.end(), ',') == 7 && std::atoi(line.c_str() + level + 1) > 0);
    }
  }
  TempDir tmp;
  const std::string trunk = gnuplot_quote(tmp.file("trunk.csv", d.trunk.text)) + " using ";
  const std::string joints = gnuplot_quote(tmp.file("joints.csv", d.joints.text)) + " using ";
  const std::string cpg = gnuplot_quote(tmp.file("cpg.csv", d.cpg.text)) + " using ";
  const std::string reward = gnuplot_quote(tmp.file("reward.csv", d.reward.text)) + " using ";
  const std::string policy = gnuplot_quote(tmp.file("policy.csv", d.policy.text)) + " using ";
  // The gait cycle of the default CPG on the gait nearest the log's β (the tripod's if none).
  walk::WalkSpec gait_spec;
  gait_spec.gait = d.beta > 0.0 ? gait_of(d.beta) : core::Gait::kTripod;
  const double cycle_s = walk::gait_cycle_s(gait_spec);
  const Table measured = cycle_means(d.planar, cycle_s);
  const std::string host = gnuplot_quote(tmp.file("host.csv", d.host.text)) + " using ";
  const std::string walked = gnuplot_quote(tmp.file("walked.csv", measured.text)) + " using ";
  const std::string waypoints = gnuplot_quote(tmp.file("waypoints.csv", d.waypoints.text)) + " using ";
  const std::string metrics = have_metrics ? gnuplot_quote(metrics_csv.string()) + " every ::1 using " : "";
  const auto need = [](const Table& t, const char* what) {
    return [&t, what] { return t.rows >= 2 ? std::string() : std::string("the log holds no ") + what; };
  };
  const std::string head = "set datafile separator ','\nset grid\nset key outside right\n";
  const auto fig_title = [&](const std::string& what) {  // a gnuplot string: ' doubled
    std::string q = "'";
    for (char c : title + ": " + what) q += c == '\'' ? std::string("''") : std::string(1, c);
    return q + "'";
  };

  std::vector<Figure> figures;
  figures.push_back({plot_figures()[0], 1200, 700, need(d.cpg, "CPG state (a firmware in another process records its own: boogie fw --telemetry)"), [&] {
    const core::Gait g = gait_of(d.beta);
    const char* number = g == core::Gait::kTripod ? "3.11" : g == core::Gait::kRipple ? "3.12" : "3.13";
    char beta[16];
    std::snprintf(beta, sizeof beta, "%.2f", d.beta);
    std::string s = head + "set title " + fig_title("CPG body layer, " + std::string(core::gait_name(g)) + " gait, beta = " + beta +
                                                   " (cf. thesis fig. " + number + ")") +
                    "\nset xlabel 't [s]'\nset ylabel 'coxa x_i (offset per leg)'\nset ytics (";
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) s += (leg ? ", '" : "'") + std::string(kLegNames[leg]) + "' " + col(5 * (5 - leg)) + "/2.0";
    s += ")\nplot ";
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      s += (leg ? ", " : "") + cpg + "1:($" + col(2 + robot::joint_index(leg, robot::Joint::kHip)) + "+" + col(5 * (5 - leg)) + "/2.0" + ") with lines lw 1.5 title 'coxa " + col(leg + 1) + "'";
    }
    return s + "\n";
  }});
  figures.push_back({plot_figures()[1], 1200, 500, need(d.cpg, "CPG state"), [&] {
    std::string s = head + "set title " + fig_title("limb layer of leg 1 (cf. thesis fig. 3.15)") + "\nset xlabel 't [s]'\nset ylabel 'x [-]'\nplot ";
    const char* names[] = {"coxa (hip)", "femur (knee)", "tibia (ankle)"};
    for (std::size_t j = 0; j < robot::kJointsPerLeg; ++j) s += (j ? ", " : "") + cpg + "1:" + col(2 + j) + " with lines lw 1.5 title '" + names[j] + "'";
    return s + "\n";
  }});
  figures.push_back({plot_figures()[2], 1200, 900, need(d.joints, "joint states"), [&] {
    std::string s = head + "set multiplot layout 3,1 title " + fig_title("joint tracking of leg 1 (cf. thesis fig. 5.6)") + "\n";
    const char* names[] = {"hip", "knee", "ankle"};
    for (std::size_t j = 0; j < robot::kJointsPerLeg; ++j) {
      s += "set xlabel 't [s]'\nset ylabel '" + std::string(names[j]) + " [deg]'\nplot " + joints + "1:($" + col(2 + robot::kNumJoints + j) +
           "*180/pi) with lines lw 2 title 'target', " + joints + "1:($" + col(2 + j) + "*180/pi) with lines lw 1.5 title 'measured'\n";
    }
    return s + "unset multiplot\n";
  }});
  figures.push_back({plot_figures()[3], 1400, 600, need(d.trunk, "trunk states"), [&] {
    return head + "set multiplot layout 1,2 title " + fig_title("trunk CG (cf. thesis fig. 6.2)") + "\n" +
           "set xlabel 't [s]'\nset ylabel 'position [m]'\nplot " + trunk + "1:2 with lines lw 2 title 'x', " + trunk +
           "1:3 with lines lw 2 title 'y', " + trunk + "1:4 with lines lw 2 title 'z'\n" +
           "set xlabel 'x [m]'\nset ylabel 'y [m]'\nset zlabel 'z [m]' rotate parallel\nset view 60,30\nset ticslevel 0\n"
           "splot " + trunk + "2:3:4 with lines lw 2 title 'CG path'\nunset multiplot\n";
  }});
  figures.push_back({plot_figures()[4], 1200, 450, need(d.trunk, "trunk states"), [&] {
    std::string s = head + "set title " + fig_title("footfall diagram (a mark: foot on the ground)") +
                    "\nset xlabel 't [s]'\nset yrange [0.5:6.5]\nset ytics (";
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) s += (leg ? ", '" : "'") + std::string(kLegNames[leg]) + "' " + col(6 - leg);
    s += ")\nunset key\nplot ";
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      s += (leg ? ", " : "") + trunk + "1:($" + col(8 + leg) + " > 0 ? " + col(6 - leg) + " : 1/0) with points pt 5 ps 0.5 lc rgb '#1f4e79'";
    }
    return s + "\n";
  }});
  figures.push_back({plot_figures()[5], 1200, 600, need(d.reward, "reward terms"), [&] {
    std::string s = head + "set title " + fig_title("reward terms per step (eq. 4.1; cf. thesis fig. 6.3)") +
                    "\nset xlabel 't [s]'\nset ylabel 'reward per step [-]'\nplot ";
    const char* names[] = {"w_vx v_x", "w_dt T_sample/T_s", "-w_y dy^2", "-w_z dz^2", "-w_pitch pitch^2"};
    for (std::size_t k = 0; k < 5; ++k) s += (k ? ", " : "") + reward + "1:" + col(2 + k) + " with lines lw 1.5 title '" + names[k] + "' noenhanced";
    s += ", " + reward + "1:7 with lines lw 3 lc rgb 'black' title 'eq. 4.1 (sum)'";
    if (d.training_reward) s += ", " + reward + "1:9 with lines lw 2 dt 2 lc rgb '#d94801' title 'training reward (with shaping)'";
    return s + "\n";
  }});
  figures.push_back({plot_figures()[6], 1200, 700, need(d.policy, "policy actions (the run had no policy)"), [&] {
    std::string s = head + "set multiplot layout 2,1 title " + fig_title("the policy's actions") + "\n";
    s += "set xlabel 't [s]'\nset ylabel 'mu [-]'\nplot " + policy + "1:2 with steps lw 2 title 'amplitude mu'\n";
    s += "set ylabel 'theta_h^k [deg]'\nplot ";
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      s += (leg ? ", " : "") + policy + "1:($" + col(3 + leg) + "*180/pi) with steps lw 1.5 title '" + kLegNames[leg] + "'";
    }
    return s + "\nunset multiplot\n";
  }});
  figures.push_back({plot_figures()[7], 1200, 600, [&] {
    return !have_metrics ? "no metrics.csv (not a boogie train run)" : episodes == 0 ? "metrics.csv holds no episode yet" : std::string();
  }, [&] {
    return head + "set title " + fig_title("episode reward (cf. thesis fig. 6.1)") + "\nset xlabel 'episode'\nset ylabel 'reward'\n" +
           (have_curriculum ? "set y2label 'terrain curriculum level'\nset y2tics\nset ytics nomirror\n" : "") + "plot " + metrics +
           "1:3 with points pt 7 ps 0.4 lc rgb '#9ecae1' title 'episode reward', " + metrics +
           "1:5 with lines lw 2 lc rgb '#08519c' title 'mean of the last 100'" +
           (have_eval ? ", " + metrics + "1:6 with linespoints lw 2 pt 7 lc rgb '#d94801' title 'noise-free eq. 4.1 score'" : std::string()) +
           (have_curriculum ? ", " + metrics + "1:7 axes x1y2 with steps lw 1.5 lc rgb '#31a354' title 'terrain level (right)'" : std::string()) + "\n";
  }});

  figures.push_back({plot_figures()[8], 1500, 520, [&] {
    return d.host.rows == 0 ? std::string("the log holds no host command (not a commanded walk)")
                            : measured.rows < 2 ? std::string("the run is shorter than two gait cycles") : std::string();
  }, [&] {
    char cycle[16];
    std::snprintf(cycle, sizeof cycle, "%.2f", cycle_s);
    const bool held = d.host_firmware;  // the firmware ran in this process
    std::string s = head + "set multiplot layout 1,3 title " + fig_title(std::string("command against the walk (measured: means over ") + cycle + " s, a gait cycle)") + "\n";
    s += "set key inside top left\nset xlabel 't [s]'\nset ylabel 'v_x along the heading [m/s]'\nplot " + host + "1:2 with steps lw 2 lc rgb '#08519c' title 'host'";
    if (held) s += ", " + host + "1:4 with lines lw 1 dt 2 lc rgb '#6baed6' title 'firmware (ramped)'";
    s += ", " + walked + "1:2 with lines lw 2 lc rgb '#d94801' title 'measured'\n";
    s += "set ylabel 'yaw rate [rad/s]'\nplot " + host + "1:3 with steps lw 2 lc rgb '#08519c' title 'host'";
    if (held) s += ", " + host + "1:5 with lines lw 1 dt 2 lc rgb '#6baed6' title 'firmware (ramped)'";
    s += ", " + walked + "1:3 with lines lw 2 lc rgb '#d94801' title 'measured'\n";
    s += "set xlabel 'x [m]'\nset ylabel 'y [m]'\nset size ratio -1\nplot " + trunk + "2:3 with lines lw 2 lc rgb '#d94801' title 'CG path'";
    if (d.waypoints.rows > 0) {
      s += ", " + waypoints + "1:2 with linespoints pt 7 ps 1.5 lw 1 dt 2 lc rgb '#08519c' title 'waypoints'";
    }
    return s + "\nunset multiplot\n";
  }});

  // The power per tick, and its mean over a gait cycle, centred, every 10th row (the stride's
  // swing averaged out).
  Table power_tick, power_mean;
  {
    const std::vector<std::pair<double, double>>& rows = d.power;
    for (const auto& [t, p] : rows) power_tick.row({t, p});
    std::size_t lo = 0, hi = 0;
    double sum = 0.0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      while (hi < rows.size() && rows[hi].first <= rows[i].first + 0.5 * cycle_s) sum += rows[hi++].second;
      while (rows[lo].first < rows[i].first - 0.5 * cycle_s) sum -= rows[lo++].second;
      if (i % 10 == 0 && rows[hi - 1].first - rows[lo].first >= 0.9 * cycle_s) power_mean.row({rows[i].first, sum / static_cast<double>(hi - lo)});
    }
  }
  const std::string power = gnuplot_quote(tmp.file("power.csv", power_tick.text)) + " using ";
  const std::string power_cycle = gnuplot_quote(tmp.file("power_mean.csv", power_mean.text)) + " using ";
  figures.push_back({plot_figures()[9], 1200, 500, need(power_tick, "measured joint angles with torques (a firmware process logs no measured angles)"), [&] {
    return head + "set title " + fig_title("mechanical power at the joints, sum of |tau q'| over the 18 joints") +
           "\nset xlabel 't [s]'\nset ylabel 'power [W]'\nplot " + power + "1:2 with lines lw 1 lc rgb '#9ecae1' title 'per tick', " + power_cycle +
           "1:2 with lines lw 2.5 lc rgb '#08519c' title 'mean over a gait cycle'\n";
  }});

  PlotReport report;
  std::vector<std::unique_ptr<io::AtomicFile>> files;
  std::string script;
  for (const Figure& f : figures) {
    if (!only.empty() && std::find(only.begin(), only.end(), f.info.stem) == only.end()) continue;
    if (const std::string why = f.missing(); !why.empty()) {
      report.skipped.emplace_back(f.info.stem, why);
      continue;
    }
    const std::string body = f.body();
    for (const char* ext : {"png", "svg"}) {
      files.push_back(std::make_unique<io::AtomicFile>(out_dir / (std::string(f.info.stem) + "." + ext)));
      files.back()->release_handle();
      const std::string size = col(static_cast<std::size_t>(f.width)) + "," + col(static_cast<std::size_t>(f.height));
      script += std::string(ext[0] == 'p' ? "set terminal pngcairo size " : "set terminal svg dynamic size ") + size +
                " font 'DejaVu Sans,10'\nset output " + gnuplot_quote(files.back()->temp_path().string()) + "\n" + body +
                "unset output\nreset\n";
    }
    report.drawn.emplace_back(f.info.stem);
  }
  if (!script.empty()) run_gnuplot(script);
  for (auto& f : files) f->commit();
  return report;
}

namespace {

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

struct PlotOptions {
  std::string run;
  std::string out;  ///< empty: the run's directory
  std::string title;
};

void run_plot(const PlotOptions& o) {
  const std::filesystem::path run = o.run;
  if (!std::filesystem::exists(run)) throw std::runtime_error("no run at '" + o.run + "'");
  const bool is_dir = std::filesystem::is_directory(run);
  const std::filesystem::path dir = is_dir ? run : run.parent_path().empty() ? std::filesystem::path(".") : run.parent_path();
  const std::filesystem::path log = is_dir ? run / "telemetry.lcmlog" : run;
  if (!std::filesystem::exists(log)) throw std::runtime_error("'" + o.run + "' holds no telemetry.lcmlog (a run of boogie walk, sim or train)");
  const std::filesystem::path out = o.out.empty() ? dir : std::filesystem::path(o.out);
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec || !std::filesystem::is_directory(out)) throw std::runtime_error("--out '" + out.string() + "' is not a directory");
  const std::string title = o.title.empty() ? std::filesystem::absolute(dir).lexically_normal().filename().string() : o.title;
  const PlotReport r = draw_run(log, is_dir ? dir / "metrics.csv" : std::filesystem::path(), out, title);

  std::string html = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Boogie: " + html_escape(title) +
                     "</title>\n<style>body{font-family:sans-serif;max-width:1450px;margin:auto}img{max-width:100%;border:1px solid #ccc}"
                     "</style></head>\n<body><h1>Boogie run: " + html_escape(title) + "</h1>\n<p>From " + html_escape(log.string()) +
                     ". Each figure links its SVG.</p>\n";
  for (const FigureInfo& f : plot_figures()) {
    const std::string stem = f.stem;
    if (std::find(r.drawn.begin(), r.drawn.end(), stem) == r.drawn.end()) continue;
    html += "<h2>" + html_escape(f.caption) + "</h2>\n<a href=\"" + stem + ".svg\"><img src=\"" + stem + ".png\" alt=\"" + stem + "\"></a>\n";
  }
  if (!r.skipped.empty()) {
    html += "<h2>Not drawn</h2><ul>\n";
    for (const auto& [stem, why] : r.skipped) html += "<li>" + stem + ": " + html_escape(why) + "</li>\n";
    html += "</ul>\n";
  }
  html += "</body></html>\n";
  io::AtomicFile index(out / "index.html");
  index.write(html);
  index.commit();
  std::printf("plotted %zu figures of %s into %s (PNG and SVG; index.html)\n", r.drawn.size(), title.c_str(), out.string().c_str());
  for (const auto& [stem, why] : r.skipped) std::printf("  not drawn: %s (%s)\n", stem.c_str(), why.c_str());
}

}  // namespace

namespace {

PlotLogRows rows_of(const RunData& d) { return {d.trunk.rows, d.joints.rows, d.cpg.rows, d.reward.rows, d.policy.rows, d.host.rows}; }

}  // namespace

PlotLogRows read_plot_log(const std::filesystem::path& log) { return rows_of(read_log(log)); }

PlotLogRows read_plot_log_from_bytes(std::string_view log, const std::string& name) { return rows_of(read_log_bytes(log, name)); }

void add_plot_command(CLI::App& app) {
  auto o = std::make_shared<PlotOptions>();
  std::string list;
  for (const FigureInfo& f : plot_figures()) list += std::string("\n  ") + f.stem + ": " + f.caption;
  CLI::App* cmd = app.add_subcommand("plot",
                                     "Draw a run's figures in the thesis' style from its LCM log (DIR/telemetry.lcmlog of boogie walk,\n"
                                     "sim or train) and, for a training run, DIR/metrics.csv; each as PNG and SVG, with an\n"
                                     "index.html linking them. A figure whose data the run lacks is listed as not drawn:" + list);
  cmd->add_option("RUN", o->run, "a run's directory, or an LCM log file")->required();
  cmd->add_option("--out", o->out, "where the figures go (default: the run's directory)");
  cmd->add_option("--title", o->title, "heads every figure (default: the run directory's name)");
  cmd->callback([o] { run_plot(*o); });
}

}  // namespace boogie::cli
