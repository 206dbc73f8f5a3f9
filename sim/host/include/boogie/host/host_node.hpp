// The host as a bus node: what it commands, as frames. The motion command every motion period
// (10 ticks), the mode and gait every mode period (100 ticks) and at once when either changes, an
// e-stop every motion period while it is asked for; nothing while silent. The walk's host (in the
// plant's process) and `boogie host` (its own process) both send through this.
#pragma once

#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "boogie/common/can/e2e.hpp"
#include "boogie/common/can/protocol.hpp"
#include "boogie/host/command.hpp"

namespace boogie::host {

class HostNode {
 public:
  /// Frames of control tick `tick` for `command`, appended to `out`.
  void emit(std::uint32_t tick, const HostCommand& command, std::vector<can::Frame>& out);
  /// The motion frame's quantisation of a command (what the firmware hears).
  static can::HostMotion motion(const HostCommand& command);

  static constexpr std::uint16_t kMotionPeriodTicks = can::find_message(can::kIdHostMotion)->period_ticks;
  static constexpr std::uint16_t kModePeriodTicks = can::find_message(can::kIdHostMode)->period_ticks;

 private:
  can::E2eSender mode_tx_{};
  can::E2eSender motion_tx_{};
  can::E2eSender estop_tx_{};
  std::optional<std::pair<can::HostModeKind, core::Gait>> last_mode_;
  bool estopping_ = false;
};

}  // namespace boogie::host
