// `boogie plot DIR`: the thesis-style figures of a run, from its LCM log (DIR/telemetry.lcmlog)
// and, for a training run, its DIR/metrics.csv; each as PNG and SVG, with an index.html.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

namespace boogie::cli {

/// The figures `boogie plot` knows, by file stem, in the order index.html shows them.
struct FigureInfo {
  const char* stem;     ///< file name without extension
  const char* caption;  ///< what it shows and which thesis figure it follows
};
const std::vector<FigureInfo>& plot_figures();

/// What draw_run drew, and what it could not (with the reason: no data of that kind in the run).
struct PlotReport {
  std::vector<std::string> drawn;
  std::vector<std::pair<std::string, std::string>> skipped;  ///< stem, why
};

/// Draws the figures named in `only` (every one when empty) from `log` (an LCM log of the
/// telemetry types) and `metrics_csv` (`boogie train`'s; empty path: none) into `out_dir` as
/// STEM.png and STEM.svg, each written atomically. `title` heads every figure.
PlotReport draw_run(const std::filesystem::path& log, const std::filesystem::path& metrics_csv, const std::filesystem::path& out_dir,
                    const std::string& title, const std::vector<std::string>& only = {});

void add_plot_command(CLI::App& app);

/// How many rows of each kind draw_run reads from `log`, with the same checks: std::runtime_error
/// naming the file if it is not a readable LCM log, holds no events, or an event of a telemetry
/// channel does not decode to its whole length (the fuzz target's entry to the reader).
struct PlotLogRows {
  std::size_t trunk = 0, joints = 0, cpg = 0, reward = 0, policy = 0, host = 0;
};
PlotLogRows read_plot_log(const std::filesystem::path& log);
/// The same from the log's bytes in memory (what read_plot_log reads the file into; the fuzz
/// target's entry), `name` naming it in the messages.
PlotLogRows read_plot_log_from_bytes(std::string_view log, const std::string& name);

}  // namespace boogie::cli
