// The firmware as a CAN node: servo feedback, foot and IMU frames in, the control tick, leg
// command frames out, with the E2E checks and the supervisor (OPERATIONAL, SAFE, E-STOPPED). It
// knows frames, ticks and its own timeouts; the runner (firmware_runner.hpp) feeds it and ticks it.
//
// SAFE and E-STOPPED command zero torque with the servos disabled (the enable bit cleared), so
// a servo that still hears the firmware goes limp exactly as one that hears nothing. Zero torque
// rather than damping: damping needs the joint velocities, and SAFE is entered precisely when
// the feedback that carries them cannot be trusted.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>

#include "boogie/common/can/e2e.hpp"
#include "boogie/common/can/protocol.hpp"
#include "boogie/common/can/quantize.hpp"
#include "boogie/core/controller.hpp"
#include "boogie/core/motion.hpp"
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
  can::E2eCounters e2e{};           ///< summed over every stream it checks (feedback, SYNC, e-stop, feet, IMU, heartbeats, host)
};

inline constexpr std::size_t kMaxBuses = 8;

template <Scalar T>
class FirmwareNode {
 public:
  explicit FirmwareNode(const FirmwareNodeConfig& config = {}) : config_(config) {}

  /// A frame from bus `bus` (< kMaxBuses) at control tick `now_tick`. One look-up in the message
  /// table finds what it is (every frame of every tick comes through here: on the MCU a frame's
  /// handling is most of a tick, docs/ARCHITECTURE.md, "The MCU port").
  void on_frame(const can::Frame& f, std::size_t bus, std::uint32_t now_tick) {
    ++counters_.frames;
    const std::size_t b = bus < kMaxBuses ? bus : kMaxBuses - 1;
    const can::MessageSpec* m = can::find_message(f.id);
    if (m == nullptr) {  // not the protocol's
      ++counters_.unexpected;
      return;
    }
    switch (m->kind) {
      case can::Kind::kEStop:
        if (accept(estop_rx_[b], f, now_tick)) state_ = FirmwareState::kEStopped;
        return;
      case can::Kind::kSync: {
        can::Sync s;
        const can::E2eStatus st = check(sync_rx_[b], f, now_tick);
        const bool readable = can::decode(f, s);
        const bool newer = !ticked_ || s.tick > last_tick_;
        if (!accepted(st)) return;
        // A late SYNC of a tick already run (its own clock ran on) never turns the count back.
        if (readable && newer) {
          last_sync_tick_ = s.tick;
          sync_since_tick_ = true;
        }
        return;
      }
      case can::Kind::kServoFeedback: {
        const std::size_t j = f.id - can::kIdServoFeedback;
        if (j >= robot::kNumJoints) return;  // the message table's ids: never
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
      case can::Kind::kFoot: {
        const std::size_t leg = f.id - can::kIdFoot;
        if (leg >= robot::kNumLegs) return;  // the message table's ids: never
        can::Foot foot;
        if (accept(foot_rx_[leg], f, now_tick) && can::decode(f, foot)) {
          body_.contact[foot.leg] = foot.contact;
          fresh_feet_ |= 1U << foot.leg;
        }
        return;
      }
      case can::Kind::kImuAttitude:
      case can::Kind::kImuRate: {
        const bool attitude = f.id == can::kIdImuAttitude;
        can::ImuTriple v;
        if (!accept(imu_rx_[attitude ? 0 : 1], f, now_tick) || !can::decode(f, v)) return;
        fresh_imu_ |= attitude ? 1U : 2U;
        for (std::size_t k = 0; k < 3; ++k) {
          if (attitude) {
            body_.rpy_rad[k] = static_cast<T>(v.v[k]) * kAngleLsb;
          } else {
            body_.rate_rad_s[k] = static_cast<T>(v.v[k]) * kRateLsb;
          }
        }
        return;
      }
      case can::Kind::kImuAccel:  // not read by the control law, but checked like every stream
        accept(imu_rx_[2], f, now_tick);
        return;
      case can::Kind::kHeartbeat: {  // the other nodes' states: checked, not acted on
        if (pending_count_ == kPendingHeartbeats || f.len > can::kClassicMaxData) {  // a flood, or not the protocol's: now
          check_heartbeat(f, b, now_tick);
          return;
        }
        PendingHeartbeat& p = pending_[(pending_head_ + pending_count_++) & (kPendingHeartbeats - 1)];
        p.id = f.id;
        p.len = f.len;
        p.bus = static_cast<std::uint8_t>(b);
        p.tick = now_tick;
        std::memcpy(p.data.data(), f.data.data(), can::kClassicMaxData);
        return;
      }
      case can::Kind::kLegCommand:  // its own kind: another firmware on the bus
        ++counters_.unexpected;
        return;
      case can::Kind::kHostMode:
      case can::Kind::kHostMotion: {
        // Checked and decoded at the start of the next host_work_tick() (supervise()): a host
        // frame that lands on the tick with every node's heartbeat, or with the couplings, then
        // costs that tick nothing (measured on the M4F: with two host frames on a heartbeat tick,
        // 10,080 instructions, over the budget). Up to 4 ticks (4 ms) of delay; an e-stop has none.
        HostSlot& slot = m->kind == can::Kind::kHostMode ? host_mode_slot_ : host_motion_slot_;
        if (f.len > can::kClassicMaxData) {  // not the protocol's: checked now, and rejected
          accept(slot.mode ? host_mode_rx_ : host_motion_rx_, f, now_tick);
          return;
        }
        take_host(slot);  // one of a kind waits: an earlier one is taken first
        slot.waiting = true;
        slot.len = f.len;
        slot.tick = now_tick;
        std::memcpy(slot.data.data(), f.data.data(), can::kClassicMaxData);
        return;
      }
    }
  }

  /// Every joint has reported since the last tick.
  bool feedback_complete() const { return fresh_joints_ == kAllJoints; }

  /// Every frame the current tick (the last SYNC's) brings has come: the joints', the feet's,
  /// and on the IMU's ticks (every 4th) its attitude and rates.
  bool inputs_complete() const {
    if (!feedback_complete() || fresh_feet_ != kAllFeet) return false;
    return last_sync_tick_ % kImuPeriodTicks != 0 || fresh_imu_ == 3U;
  }
  static constexpr std::uint16_t kImuPeriodTicks = can::find_message(can::kIdImuAttitude)->period_ticks;

  /// The tick about to run: the last SYNC's, or — when no SYNC has come on any bus since the
  /// last tick (every one lost) — the one after the last tick's, as the node's own clock runs on.
  std::uint32_t begin_tick() {
    last_sync_tick_ = next_tick();
    return last_sync_tick_;
  }
  /// The tick the frames now arriving belong to (what begin_tick() will return).
  std::uint32_t next_tick() const { return sync_since_tick_ || !ticked_ ? last_sync_tick_ : last_tick_ + 1; }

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
    if (host_work_tick(now_tick)) {  // (up to 4 ticks after they came)
      take_host(host_mode_slot_);
      take_host(host_motion_slot_);
    }
    // One waiting heartbeat a tick, not one of this tick's own: the tick that brings them all is
    // the one to spare. (An equality: the tick count may wrap.)
    if (pending_count_ > 0 && pending_[pending_head_].tick != now_tick) check_oldest_heartbeat();
  }

  /// The six command frames for the torques the control law computed (zero and disabled unless
  /// OPERATIONAL and the law powers the servos); clears the feedback- and inputs-complete flags and
  /// the host's inbox for the next tick.
  const std::array<can::Frame, robot::kNumLegs>& commands(const std::array<T, robot::kNumJoints>& tau_Nm, bool servos_on = true) {
    const bool enabled = state_ == FirmwareState::kOperational && servos_on;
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
    host_.mode_new = false;
    host_.motion_new = false;
    sync_since_tick_ = false;
    ticked_ = true;
    last_tick_ = last_sync_tick_;
    return commands_;
  }

  /// The firmware's heartbeat frame, carrying its state. The port sends it on every bus at the
  /// message table's period (kHeartbeatPeriodTicks), and before the first SYNC to announce the
  /// node: the time master starts ticking once it has heard it on every bus. `flags`: the robot's
  /// mode (core::RobotMode), for the host.
  can::Frame heartbeat(std::uint8_t flags = 0) {
    can::NodeState st = can::NodeState::kOperational;
    if (state_ == FirmwareState::kSafe) st = can::NodeState::kSafe;
    if (state_ == FirmwareState::kEStopped) st = can::NodeState::kEStopped;
    return can::encode(can::Heartbeat{can::Node::kFirmware, st, flags}, heartbeat_tx_);
  }
  static constexpr std::uint16_t kHeartbeatPeriodTicks = can::find_message(can::heartbeat_id(can::Node::kFirmware))->period_ticks;

  FirmwareState state() const { return state_; }
  /// The counts so far; the heartbeats still waiting to be checked are checked first.
  const FirmwareNodeCounters& counters() {
    take_host(host_mode_slot_);
    take_host(host_motion_slot_);
    for (std::size_t n = pending_count_; n > 0; --n) check_oldest_heartbeat();
    counters_.feedback_e2e = {};
    for (const can::E2eReceiver& r : feedback_rx_) counters_.feedback_e2e += r.counters();
    counters_.e2e = counters_.feedback_e2e;
    for (const can::E2eReceiver& r : sync_rx_) counters_.e2e += r.counters();
    for (const can::E2eReceiver& r : estop_rx_) counters_.e2e += r.counters();
    for (const can::E2eReceiver& r : foot_rx_) counters_.e2e += r.counters();
    for (const can::E2eReceiver& r : imu_rx_) counters_.e2e += r.counters();
    for (const can::E2eReceiver& r : heartbeat_rx_) counters_.e2e += r.counters();
    for (const can::E2eReceiver& r : master_heartbeat_rx_) counters_.e2e += r.counters();
    counters_.e2e += host_mode_rx_.counters();
    counters_.e2e += host_motion_rx_.counters();
    return counters_;
  }
  std::uint32_t last_sync_tick() const { return last_sync_tick_; }
  /// Heartbeats received and not yet checked (they are checked one a tick).
  std::size_t heartbeats_waiting() const { return pending_count_; }
  const JointSensors<T>& sensors() const { return sensors_; }
  /// The latest measured torques, attitude, rates and foot contacts (what the policy observes).
  const BodySensors<T>& body() const { return body_; }
  /// The host's frames accepted since the last tick's commands (those of the tick before).
  const HostInbox& host() const { return host_; }

 private:
  // The wire's LSBs in T, converted at compile time (no double arithmetic at run time on the MCU).
  static constexpr T kAngleLsb = static_cast<T>(can::kAngleLsb_rad);
  static constexpr T kRateLsb = static_cast<T>(can::kRateLsb_rad_s);
  static constexpr T kTorqueLsb = static_cast<T>(can::kTorqueLsb_Nm);

  static constexpr bool accepted(can::E2eStatus st) { return st == can::E2eStatus::kOk || st == can::E2eStatus::kFirst; }

  /// The E2E verdict on `f`; a rejection is counted.
  can::E2eStatus check(can::E2eReceiver& rx, const can::Frame& f, std::uint32_t now_tick) {
    const can::E2eStatus st = rx.check(f, can::protection_id(f.id), now_tick);
    if (!accepted(st)) ++counters_.rejected;
    return st;
  }
  bool accept(can::E2eReceiver& rx, const can::Frame& f, std::uint32_t now_tick) { return accepted(check(rx, f, now_tick)); }

  /// A host frame waiting in `slot`: its E2E check (with the tick it came in) and decoding into
  /// the inbox.
  struct HostSlot {
    bool mode = false;  ///< a mode frame (else a motion frame)
    bool waiting = false;
    std::uint8_t len = 0;
    std::uint32_t tick = 0;
    std::array<std::uint8_t, can::kClassicMaxData> data{};
  };
  void take_host(HostSlot& slot) {
    if (!slot.waiting) return;
    slot.waiting = false;
    can::Frame f;
    f.id = slot.mode ? can::kIdHostMode : can::kIdHostMotion;
    f.len = slot.len;
    std::memcpy(f.data.data(), slot.data.data(), can::kClassicMaxData);
    if (slot.mode) {
      can::HostMode mode;
      if (accept(host_mode_rx_, f, slot.tick) && can::decode(f, mode)) {
        host_.mode = mode;
        host_.mode_new = true;
      }
    } else {
      can::HostMotion motion;
      if (accept(host_motion_rx_, f, slot.tick) && can::decode(f, motion)) {
        host_.motion = motion;
        host_.motion_new = true;
      }
    }
  }

  /// A heartbeat's E2E check, with the tick it came in.
  void check_heartbeat(const can::Frame& f, std::size_t b, std::uint32_t tick) {
    // The time master's goes out on every bus with one counter: one receiver per bus, as SYNC.
    const std::size_t i = heartbeat_index(f.id);
    if (f.id == can::heartbeat_id(can::Node::kSimulator)) {
      accept(master_heartbeat_rx_[b], f, tick);
    } else if (i < heartbeat_rx_.size()) {
      accept(heartbeat_rx_[i], f, tick);
    }
  }
  /// Checks the oldest waiting heartbeat (pending_count_ > 0), with the tick it came in.
  void check_oldest_heartbeat() {
    const PendingHeartbeat& p = pending_[pending_head_];
    can::Frame f;
    f.id = p.id;
    f.len = p.len;
    std::memcpy(f.data.data(), p.data.data(), can::kClassicMaxData);
    check_heartbeat(f, p.bus, p.tick);
    pending_head_ = (pending_head_ + 1) & (kPendingHeartbeats - 1);
    --pending_count_;
  }
  /// Heartbeats wait to be checked, one a tick (in supervise()). The tick that
  /// brings them all, every kHeartbeatPeriodTicks-th, then costs about what another does: on the
  /// M4F it carried 40 frames against 28 and 10,760 instructions against 8,300 on average
  /// (docs/ARCHITECTURE.md, "The MCU port"). Nothing acts on a heartbeat, so only the moment its
  /// E2E counts grow moves; counters() checks what still waits. A waiting one keeps its 8 bytes
  /// (a heartbeat has 4): copying a whole 64-byte frame cost as much as checking it.
  static constexpr std::size_t kPendingHeartbeats = 32;  // a tick's 10 nodes' and 8 buses' time master's, and room (a power of 2)
  static_assert((kPendingHeartbeats & (kPendingHeartbeats - 1)) == 0);
  struct PendingHeartbeat {
    std::uint16_t id;
    std::uint8_t len;
    std::uint8_t bus;
    std::uint32_t tick;
    std::array<std::uint8_t, can::kClassicMaxData> data;
  };
  std::array<PendingHeartbeat, kPendingHeartbeats> pending_{};
  std::size_t pending_head_ = 0;
  std::size_t pending_count_ = 0;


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
  bool sync_since_tick_ = false;
  bool ticked_ = false;
  std::uint32_t last_tick_ = 0;  // the tick the last commands answered
  std::array<can::E2eReceiver, robot::kNumJoints> feedback_rx_{};
  std::array<can::E2eReceiver, kMaxBuses> sync_rx_{};
  std::array<can::E2eReceiver, kMaxBuses> estop_rx_{};
  std::array<can::E2eReceiver, robot::kNumLegs> foot_rx_{};
  std::array<can::E2eReceiver, 3> imu_rx_{};  // attitude, rate, acceleration
  static constexpr std::size_t heartbeat_index(std::uint16_t id) {
    for (std::size_t i = 0; i < can::kHeartbeatNodes.size(); ++i) {
      if (can::heartbeat_id(can::kHeartbeatNodes[i]) == id) return i;
    }
    return can::kHeartbeatNodes.size();
  }
  std::array<can::E2eReceiver, can::kHeartbeatNodes.size()> heartbeat_rx_{};
  std::array<can::E2eReceiver, kMaxBuses> master_heartbeat_rx_{};
  can::E2eReceiver host_mode_rx_{};
  can::E2eReceiver host_motion_rx_{};
  HostSlot host_mode_slot_{true};
  HostSlot host_motion_slot_{false};
  HostInbox host_{};
  std::array<can::E2eSender, robot::kNumLegs> command_tx_{};
  can::E2eSender heartbeat_tx_{};
  std::array<can::Frame, robot::kNumLegs> commands_{};
  std::uint32_t feedback_faults_ = 0;
  std::uint32_t last_sync_tick_ = 0;
  FirmwareNodeCounters counters_{};
};

}  // namespace boogie::core
