// Running Debian's gnuplot on a script: the plotting back end of the desktop tools.
#pragma once

#include <string>

namespace boogie::cli {

/// Runs `gnuplot` on the script text; throws std::runtime_error (one line) if gnuplot is missing
/// or fails.
void run_gnuplot(const std::string& script);

/// Quotes a path for a gnuplot string literal.
std::string gnuplot_quote(const std::string& text);

}  // namespace boogie::cli
