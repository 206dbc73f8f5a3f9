// What `boogie walk` writes: summary.json and trace.csv (its plots are `boogie plot`'s).
#pragma once

#include <filesystem>
#include <string>

#include "boogie/walk/walk.hpp"

namespace boogie::cli {

/// E2E fault counters as a JSON object.
std::string e2e_json(const can::E2eCounters& c);
/// The firmware supervisor's state as the summaries write it: operational, safe, e-stopped.
const char* state_name(core::FirmwareState s);
/// What a bus's fault injection did, as a JSON object.
std::string faults_json(const bus::FaultCounters& c);

/// The summary as JSON. Wall-clock fields are written only with `with_timing`, so that the same
/// command gives a byte-identical file (docs/ARCHITECTURE.md, "Determinism").
std::string summary_json(const walk::WalkSummary& s, bool with_timing);
/// A person's reading of the summary, several lines.
std::string summary_text(const walk::WalkSummary& s);
/// One row per control tick: t_s, trunk pose, joint angles, targets, torques, contacts.
std::string trace_csv(const walk::WalkResult& r);

}  // namespace boogie::cli
