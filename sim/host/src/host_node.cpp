#include "boogie/host/host_node.hpp"

#include "boogie/common/can/quantize.hpp"

namespace boogie::host {

can::HostMotion HostNode::motion(const HostCommand& c) {
  return {can::quantize<std::int16_t>(c.vx_mps, can::kSpeedLsb_mps), 0, can::quantize<std::int16_t>(c.wz_rad_s, can::kRateLsb_rad_s)};
}

void HostNode::emit(std::uint32_t tick, const HostCommand& c, std::vector<can::Frame>& out) {
  const bool estop = c.action == Action::kEStop;
  if (estop && (!estopping_ || tick % kMotionPeriodTicks == 0)) out.push_back(can::encode(can::EStop{can::Node::kHost, 0}, estop_tx_));
  estopping_ = estop;
  if (c.action == Action::kSilent || estop) {
    last_mode_.reset();  // a mode frame at once when the host speaks again
    return;
  }
  const auto mode = mode_of(c.action);
  if (!mode) return;
  const std::pair<can::HostModeKind, core::Gait> now{*mode, c.gait};
  if (tick % kModePeriodTicks == 0 || last_mode_ != now) {
    out.push_back(can::encode(can::HostMode{*mode, static_cast<std::uint8_t>(c.gait)}, mode_tx_));
    last_mode_ = now;
  }
  if (tick % kMotionPeriodTicks == 0) out.push_back(can::encode(motion(c), motion_tx_));
}

}  // namespace boogie::host
