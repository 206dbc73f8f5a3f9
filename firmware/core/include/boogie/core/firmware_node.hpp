// The firmware as a CAN node: servo feedback, foot and IMU frames in, the control tick, leg
// command frames out, with the E2E checks and the supervisor (OPERATIONAL, SAFE, E-STOPPED). Portable: the
// port only moves frames between the bus and this class.
//
// SAFE and E-STOPPED command zero torque with the servos disabled (the enable bit cleared), so
// a servo that still hears the firmware goes limp exactly as one that hears nothing. Zero torque
// rather than damping: damping needs the joint velocities, and SAFE is entered precisely when
// the feedback that carries them cannot be trusted.
#pragma once

#include <array>
#include <cstdint>

#include "boogie/common/can/e2e.hpp"
#include "boogie/common/can/protocol.hpp"
#include "boogie/common/can/quantize.hpp"
#include "boogie/core/controller.hpp"
#include "boogie/core/policy_io.hpp"

namespace boogie::core {

struct FirmwareNodeConfig {
  /// SAFE when a joint's feedback has not been accepted for this many ticks.
  std::uint32_t feedback_timeout_ticks = 3;
  /// SAFE when the E2E faults (CRC, repetition, wrong sequence) of the feedback pass this count
  /// in a leaky bucket that drains one per tick (so a fault rate above 1 per tick trips it).
  std::uint32_t e2e_fault_limit = 50;
};

enum class FirmwareState : std::uint8_t { kOperational, kSafe, kEStopped };

struct FirmwareNodeCounters {
  std::uint32_t frames = 0;      ///< frames seen
  std::uint32_t unexpected = 0;  ///< ids the firmware does not read: ignored
  std::uint32_t rejected = 0;    ///< failed the E2E check: ignored
  std::uint32_t ticks = 0;
  std::uint32_t safe_entries = 0;
  can::E2eCounters feedback_e2e{};  ///< summed over the 18 feedback streams
};

inline constexpr std::size_t kMaxBuses = 8;

template <Scalar T>
class FirmwareNode {
 public:
  explicit FirmwareNode(const FirmwareNodeConfig& config = {}) : config_(config) {}

  /// A frame from bus `bus` (< kMaxBuses) at control tick `now_tick`.
  void on_frame(const can::Frame& f, std::size_t bus, std::uint32_t now_tick) {
    ++counters_.frames;
    const std::size_t b = bus < kMaxBuses ? bus : kMaxBuses - 1;
    if (f.id == can::kIdEStop) {
      if (accept(estop_rx_[b], f, now_tick)) state_ = FirmwareState::kEStopped;
      return;
    }
    if (f.id == can::kIdSync) {
      can::Sync s;
      if (accept(sync_rx_[b], f, now_tick) && can::decode(f, s)) last_sync_tick_ = s.tick;
      return;
    }
    if (f.id >= can::kIdServoFeedback && f.id < can::servo_feedback_id(robot::kNumJoints)) {
      const std::size_t j = f.id - can::kIdServoFeedback;
      can::ServoFeedback fb;
      const can::E2eStatus st = feedback_rx_[j].check(f, can::protection_id(f.id), now_tick);
      if (st == can::E2eStatus::kCrcError || st == can::E2eStatus::kRepeated || st == can::E2eStatus::kWrongSequence) {
        ++counters_.rejected;
        ++feedback_faults_;
        return;
      }
      if (!can::decode(f, fb)) return;
      sensors_.q_rad[j] = static_cast<T>(fb.angle) * kAngleLsb;
      sensors_.qd_rad_s[j] = static_cast<T>(fb.velocity) * kRateLsb;
      body_.tau_Nm[j] = static_cast<T>(fb.torque) * kTorqueLsb;
      fresh_joints_ |= 1U << j;
      return;
    }
    if (f.id >= can::kIdFoot && f.id < can::foot_id(robot::kNumLegs)) {
      can::Foot m;
      if (accept(foot_rx_[f.id - can::kIdFoot], f, now_tick) && can::decode(f, m)) {
        body_.contact[m.leg] = m.contact;
        fresh_feet_ |= 1U << m.leg;
      }
      return;
    }
    if (f.id == can::kIdImuAttitude || f.id == can::kIdImuRate) {
      const bool attitude = f.id == can::kIdImuAttitude;
      can::ImuTriple m;
      if (!accept(imu_rx_[attitude ? 0 : 1], f, now_tick) || !can::decode(f, m)) return;
      fresh_imu_ |= attitude ? 1U : 2U;
      for (std::size_t k = 0; k < 3; ++k) {
        if (attitude) {
          body_.rpy_rad[k] = static_cast<T>(m.v[k]) * kAngleLsb;
        } else {
          body_.rate_rad_s[k] = static_cast<T>(m.v[k]) * kRateLsb;
        }
      }
      return;
    }
    const bool own_command = f.id >= can::kIdLegCommand && f.id < can::leg_command_id(robot::kNumLegs);
    if (can::find_message(f.id) == nullptr || own_command) ++counters_.unexpected;  // not the protocol's, or its own kind
  }

  /// Every joint has reported since the last tick.
  bool feedback_complete() const { return fresh_joints_ == kAllJoints; }

  /// Every frame the current tick (the last SYNC's) brings has come: the joints', the feet's,
  /// and on the IMU's ticks (every 4th) its attitude and rates. A lock-stepped port ticks on
  /// this, so that what the policy observes never depends on the order frames arrive in.
  bool inputs_complete() const {
    if (!feedback_complete() || fresh_feet_ != kAllFeet) return false;
    return last_sync_tick_ % kImuPeriodTicks != 0 || fresh_imu_ == 3U;
  }
  static constexpr std::uint16_t kImuPeriodTicks = can::find_message(can::kIdImuAttitude)->period_ticks;

  /// The supervisor's step at the start of a tick (before the control law runs on sensors()).
  /// OPERATIONAL -> SAFE on stale feedback or too many E2E faults; SAFE -> OPERATIONAL once
  /// every stream is fresh and the bucket has drained to half the limit. E-STOPPED is left only
  /// by a restart.
  void supervise(std::uint32_t now_tick) {
    ++counters_.ticks;
    bool stale = false;
    for (can::E2eReceiver& r : feedback_rx_) stale = r.stale(now_tick, config_.feedback_timeout_ticks) || stale;
    if (state_ == FirmwareState::kOperational && (stale || feedback_faults_ > config_.e2e_fault_limit)) {
      state_ = FirmwareState::kSafe;
      ++counters_.safe_entries;
    } else if (state_ == FirmwareState::kSafe && !stale && feedback_faults_ <= config_.e2e_fault_limit / 2) {
      state_ = FirmwareState::kOperational;
    }
    if (feedback_faults_ > 0) --feedback_faults_;
  }

  /// The six command frames for the torques the control law computed (zero and disabled unless
  /// OPERATIONAL); clears the feedback- and inputs-complete flags for the next tick.
  const std::array<can::Frame, robot::kNumLegs>& commands(const std::array<T, robot::kNumJoints>& tau_Nm) {
    const bool enabled = state_ == FirmwareState::kOperational;
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
      can::LegCommand c{static_cast<std::uint8_t>(leg), enabled, {}, static_cast<std::uint8_t>(last_sync_tick_ & 7U)};
      for (std::size_t j = 0; j < robot::kJointsPerLeg; ++j) {
        c.tau[j] = enabled ? can::torque_command(tau_Nm[leg * robot::kJointsPerLeg + j]) : std::int16_t{0};
      }
      can::encode_into(commands_[leg], c, command_tx_[leg]);
    }
    fresh_joints_ = 0;
    fresh_feet_ = 0;
    fresh_imu_ = 0;
    return commands_;
  }

  /// The firmware's heartbeat frame, carrying its state. The port sends it on every bus at the
  /// message table's period (kHeartbeatPeriodTicks), and before the first SYNC to announce the
  /// node: the time master starts ticking once it has heard it on every bus.
  can::Frame heartbeat() {
    can::NodeState st = can::NodeState::kOperational;
    if (state_ == FirmwareState::kSafe) st = can::NodeState::kSafe;
    if (state_ == FirmwareState::kEStopped) st = can::NodeState::kEStopped;
    return can::encode(can::Heartbeat{can::Node::kFirmware, st, 0}, heartbeat_tx_);
  }
  static constexpr std::uint16_t kHeartbeatPeriodTicks = can::find_message(can::heartbeat_id(can::Node::kFirmware))->period_ticks;

  FirmwareState state() const { return state_; }
  const FirmwareNodeCounters& counters() {
    counters_.feedback_e2e = {};
    for (const can::E2eReceiver& r : feedback_rx_) counters_.feedback_e2e += r.counters();
    return counters_;
  }
  std::uint32_t last_sync_tick() const { return last_sync_tick_; }
  const JointSensors<T>& sensors() const { return sensors_; }
  /// The latest measured torques, attitude, rates and foot contacts (what the policy observes).
  const BodySensors<T>& body() const { return body_; }

 private:
  // The wire's LSBs in T, converted at compile time (no double arithmetic at run time on the MCU).
  static constexpr T kAngleLsb = static_cast<T>(can::kAngleLsb_rad);
  static constexpr T kRateLsb = static_cast<T>(can::kRateLsb_rad_s);
  static constexpr T kTorqueLsb = static_cast<T>(can::kTorqueLsb_Nm);

  bool accept(can::E2eReceiver& rx, const can::Frame& f, std::uint32_t now_tick) {
    const can::E2eStatus st = rx.check(f, can::protection_id(f.id), now_tick);
    if (st == can::E2eStatus::kOk || st == can::E2eStatus::kFirst) return true;
    ++counters_.rejected;
    return false;
  }


  FirmwareNodeConfig config_;
  FirmwareState state_ = FirmwareState::kOperational;
  JointSensors<T> sensors_{};
  BodySensors<T> body_{};
  // What has come since the last tick's commands, one bit each (so that the port's check after
  // every frame is one comparison): joints, feet, IMU attitude (bit 0) and rates (bit 1).
  static constexpr std::uint32_t kAllJoints = (1U << robot::kNumJoints) - 1U;
  static constexpr std::uint32_t kAllFeet = (1U << robot::kNumLegs) - 1U;
  std::uint32_t fresh_joints_ = 0;
  std::uint32_t fresh_feet_ = 0;
  std::uint32_t fresh_imu_ = 0;
  std::array<can::E2eReceiver, robot::kNumJoints> feedback_rx_{};
  std::array<can::E2eReceiver, kMaxBuses> sync_rx_{};
  std::array<can::E2eReceiver, kMaxBuses> estop_rx_{};
  std::array<can::E2eReceiver, robot::kNumLegs> foot_rx_{};
  std::array<can::E2eReceiver, 2> imu_rx_{};  // attitude, rate
  std::array<can::E2eSender, robot::kNumLegs> command_tx_{};
  can::E2eSender heartbeat_tx_{};
  std::array<can::Frame, robot::kNumLegs> commands_{};
  std::uint32_t feedback_faults_ = 0;
  std::uint32_t last_sync_tick_ = 0;
  FirmwareNodeCounters counters_{};
};

}  // namespace boogie::core
