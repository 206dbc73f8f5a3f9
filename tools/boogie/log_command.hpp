// `boogie log`: LCM logs (a run's telemetry.lcmlog) and candump logs (a run's can*.log) to CSV.
#pragma once

#include <cstddef>
#include <istream>
#include <map>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

namespace boogie::cli {

void add_log_command(CLI::App& app);

/// One channel's CSV as `boogie log` writes it: the header line (without its newline), the rows.
struct CsvTable {
  std::string header;
  std::string rows;
  std::size_t count = 0;  ///< rows
};

/// The CSV of every Boogie telemetry channel of the LCM log `path`, by channel; `unknown` counts
/// the events on other channels. Throws std::runtime_error if the log cannot be read, a message
/// does not decode, or it holds no Boogie telemetry.
std::map<std::string, CsvTable> lcm_log_tables(const std::string& path, std::size_t& unknown);
/// The same from the log's bytes in memory (what lcm_log_tables reads the file into; the fuzz
/// target's entry), `path` naming it in the messages.
std::map<std::string, CsvTable> lcm_log_tables_from_bytes(std::string_view log, const std::string& path, std::size_t& unknown);

/// The CSV rows (no header) of the candump log read from `in`, `path` naming it in the messages;
/// `frames` counts them. Throws std::runtime_error at the first line that is not a candump line.
std::string candump_rows(std::istream& in, const std::string& path, std::size_t& frames);

}  // namespace boogie::cli
