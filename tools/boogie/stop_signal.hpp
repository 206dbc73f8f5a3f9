// SIGINT and SIGTERM as a request to stop: long commands (walk, sim, fw, train) finish the tick
// or episode they are in, write everything up to it, and exit 128 + the signal's number.
#pragma once

#include <atomic>

namespace boogie::cli {

/// Installs the handlers (once) and returns the flag they set.
const std::atomic<bool>& catch_stop_signals();
/// The signal that set the flag (SIGINT or SIGTERM), 0 if none came.
int stop_signal();

}  // namespace boogie::cli
