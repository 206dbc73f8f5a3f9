#include "cpg_command.hpp"

#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "boogie/core/joint_map.hpp"
#include "boogie/io/atomic_file.hpp"
#include "cpg_trace.hpp"
#include "gnuplot.hpp"
#include "options.hpp"

namespace boogie::cli {

namespace {

struct CpgOptions {
  GaitOptions gait;
  std::string coupling = "default";
  std::string number = "float";
  std::string csv;
  std::string plot;
  bool quiet = false;
};

std::string plot_script(const std::string& csv, const std::string& png, const CpgRunSpec& spec, const std::string& coupling) {
  // Column of x of oscillator i (0-based) in the CSV: t_s is column 1, then x, y pairs.
  const auto x_col = [](std::size_t i) { return std::to_string(2 + 2 * i); };
  const auto q_col = [](std::size_t i) { return std::to_string(2 + 2 * robot::kNumJoints + i); };
  const std::string gait(core::gait_name(spec.gait));
  std::string s;
  s += "set terminal pngcairo size 1200,1100 font 'DejaVu Sans,10'\n";
  s += "set output " + gnuplot_quote(png) + "\n";
  s += "set datafile separator ','\nset key outside right\nset grid\n";
  s += "set multiplot layout 3,1 title 'Boogie CPG: " + gait + " gait, " + coupling + " coupling, mu = " +
       std::to_string(spec.mu).substr(0, 4) + "'\n";
  // Coxa traces stacked, leg 1 on top, each offset by 2.5 so the pattern reads like a footfall diagram.
  s += "set title 'Body layer: coxa oscillator outputs x_i, stacked (cf. thesis figs. 3.11-3.13)'\n";
  s += "set xlabel 't [s]'\nset ylabel 'x_i (offset per leg)'\nset ytics (";
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    s += (leg ? ", " : "") + std::string("'leg ") + std::to_string(leg + 1) + "' " + std::to_string(2.5 * double(5 - leg));
  }
  s += ")\nset yrange [-1.5:14]\nplot ";
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    s += (leg ? ", " : "") + gnuplot_quote(csv) + " every ::1 using 1:($" + x_col(robot::joint_index(leg, robot::Joint::kHip)) +
         "+" + std::to_string(2.5 * double(5 - leg)) + ") with lines lw 1.5 title 'coxa " + std::to_string(leg + 1) + "'";
  }
  s += "\nset ytics auto\nset yrange [*:*]\nset ylabel 'x [-]'";
  s += "\nset title 'Limb layer of leg 1 (cf. thesis fig. 3.15)'\nplot ";
  const char* names[] = {"coxa (hip)", "femur (knee)", "tibia (ankle)"};
  for (std::size_t j = 0; j < robot::kJointsPerLeg; ++j) {
    s += (j ? ", " : "") + gnuplot_quote(csv) + " every ::1 using 1:" + x_col(j) + " with lines lw 1.5 title '" + names[j] + "'";
  }
  s += "\nset title 'Joint targets of leg 1 after the joint map'\nset ylabel 'q_{ref} [deg]'\nplot ";
  for (std::size_t j = 0; j < robot::kJointsPerLeg; ++j) {
    s += (j ? ", " : "") + gnuplot_quote(csv) + " every ::1 using 1:($" + q_col(j) + "*180/pi) with lines lw 1.5 title '" +
         names[j] + "'";
  }
  s += "\nunset multiplot\n";
  return s;
}

void run(const CpgOptions& o) {
  // Validate everything before any work, so a bad option never leaves a half-written output.
  const GaitChoice choice = resolve(o.gait);
  CpgRunSpec spec;
  spec.gait = choice.gait;
  spec.config = choice.config;
  if (o.coupling == "thesis") spec.config.cpg = core::CpgConfig::thesis();
  else if (o.coupling == "default") spec.config.cpg = core::CpgConfig{};
  else throw std::runtime_error("unknown coupling '" + o.coupling + "' (thesis or default)");
  if (o.number == "fixed") spec.number = NumberType::kFixed;
  else if (o.number != "float") throw std::runtime_error("unknown number type '" + o.number + "' (float or fixed)");
  require_valid(spec.config);
  spec.duration_s = choice.duration_s;
  spec.seed = o.gait.seed;
  spec.mu = choice.mu;
  spec.theta_hk_rad = choice.theta_hk_rad;

  io::AtomicFile csv(o.csv);  // fails now if the path is not writable
  std::unique_ptr<io::AtomicFile> png;
  if (!o.plot.empty()) png = std::make_unique<io::AtomicFile>(o.plot);

  const auto trace = run_cpg(spec);
  csv.write(to_csv(trace));
  csv.commit();
  if (png) {
    png->release_handle();
    run_gnuplot(plot_script(o.csv, png->temp_path().string(), spec, o.coupling));
    png->commit();
  }

  if (!o.quiet) {
    const CpgSummary sum = summarise(trace, spec.gait);
    const auto pattern = core::gait_pattern(spec.gait);
    std::printf("%s gait, %s coupling, %s, %.1f s at %.0f Hz, seed %llu\n", o.gait.gait.c_str(), o.coupling.c_str(),
                o.number.c_str(), spec.duration_s, spec.config.rate_hz, static_cast<unsigned long long>(spec.seed));
    std::printf("  leg:                 ");
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) std::printf("%8zu", leg + 1);
    std::printf("\n  touchdown lag [deg]: ");
    for (double lag : sum.lag_cycles) std::printf("%8.1f", 360.0 * lag);
    std::printf("\n  wanted        [deg]: ");
    for (double lag : pattern.touchdown_offset_cycles) std::printf("%8.1f", 360.0 * lag);
    std::printf("\n  duty factor:         ");
    for (double d : sum.duty_factor) std::printf("%8.3f", d);
    std::printf("   (beta %.3f)\n", pattern.duty_factor);
    // The verdict line starts with "locked" or "not locked": locked means every cycle of the
    // second half has every lag within 3 deg of the wanted one.
    if (sum.worst_lag_error_deg < 3.0 && sum.locked_at_s >= 0.0) {
      std::printf("locked within 3 deg from t = %.2f s; worst error in the second half %.2f deg\n", sum.locked_at_s,
                  sum.worst_lag_error_deg);
    } else {
      std::printf("not locked within 3 deg in the second half (worst error %.1f deg)\n", sum.worst_lag_error_deg);
    }
    std::printf("  wrote %s%s%s\n", o.csv.c_str(), o.plot.empty() ? "" : " and ", o.plot.c_str());
  }
}

}  // namespace

void add_cpg_command(CLI::App& app) {
  auto opts = std::make_shared<CpgOptions>();
  CLI::App* cmd = app.add_subcommand(
      "cpg",
      "Integrate the two-layer CPG network alone (no plant) and write its trace.\n"
      "Every oscillator starts at x = 0, y uniform in [-1, 1] from the seed (thesis 3.2.4);\n"
      "joints follow their targets ideally. Prints the measured lags and duty factors.");
  add_gait_options(*cmd, opts->gait, "seed of the random initial state");
  cmd->add_option("--coupling", opts->coupling,
                  "default: diffusive coupling in time phase (locks all gaits);\n"
                  "thesis: eq. 3.9 as printed with a = 5, k = 0.5 and table 3.1 as printed")
      ->capture_default_str();
  cmd->add_option("--number", opts->number, "controller number type: float or fixed (Q7.24 control, Q4.27 CPG)")
      ->capture_default_str();
  cmd->add_option("--csv", opts->csv, "output CSV: t_s, x_ and y_ of the 18 oscillators, the 18 joint targets [rad]")
      ->required();
  cmd->add_option("--plot", opts->plot, "output PNG: coxa traces (figs. 3.11-3.13), limb layer of leg 1 (fig. 3.15), targets");
  cmd->add_flag("--quiet", opts->quiet, "print nothing on success");
  cmd->callback([opts] { run(*opts); });
}

}  // namespace boogie::cli
