// A walk's record as LCM telemetry (telemetry/lcm): per traced tick the trunk, the joints and
// the applied torques, and at the end each bus's statistics.
#pragma once

#include "boogie/telemetry/lcm_log.hpp"
#include "boogie/walk/walk.hpp"

namespace boogie::cli {

/// Publishes `result` into `log` (not committed).
void publish_walk(const walk::WalkResult& result, telemetry::LcmLogWriter& log);

}  // namespace boogie::cli
