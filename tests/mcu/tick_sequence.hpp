// The same closed sequence on the host and on the MCU, hashed: servo feedback frames (angles from
// a fixed integer pattern, as the servos would send them) go through the firmware's runner (the
// node's E2E and supervisor, the shipped policy in int16 from policies/default_policy.hpp, the
// float controller), whose frames sent, joint targets and the policy's actions are hashed every
// tick; the fixed-point controller runs on the same angles. Integers and the
// core only: no double, no libc, so the two builds must agree bit for bit.
#pragma once

#include <cstdint>
#include <cstring>

#include "boogie/common/can/protocol.hpp"
#include "boogie/core/controller.hpp"
#include "boogie/core/firmware_runner.hpp"
#include "boogie/mps2/fnv1a.hpp"
#include "default_policy.hpp"

namespace boogie::mcu_test {

using Hash = mps2::Fnv1a;

/// The encoder angle of joint j at tick k [counts of can::kAngleLsb_rad]: near the standing
/// pose, with a slow pattern that keeps every joint moving.
inline std::int16_t angle_counts(std::size_t j, std::uint32_t k) {
  static constexpr std::int16_t kPose[3] = {0, 1000, -15708};  // hip 0, knee 0.1 rad, ankle −π/2
  const auto phase = static_cast<std::int32_t>((k * (7U + 3U * static_cast<std::uint32_t>(j))) % 2000U);
  const std::int32_t wave = (phase < 1000 ? phase : 2000 - phase) - 500;  // a triangle, ±500 counts
  return static_cast<std::int16_t>(kPose[j % 3] + wave);
}

/// μ = 1 and the tripod's aligned lag −π/2 in T (made at compile time: no double at run time).
template <class T>
constexpr core::CpgInput<T> tripod_input() {
  core::CpgInput<T> in{};
  in.mu = lit<T>(1.0);
  for (T& t : in.theta_hk_rad) t = lit<T>(-0.5 * robot::kPi);
  return in;
}

struct Result {
  std::uint32_t float_hash;
  std::uint32_t fixed_hash;
};

/// The closed sequence's CAN driver: tick k's 18 feedback frames (angle_counts, encoded and
/// E2E-protected as the servos send them, one at a time as a receive FIFO is read), and what the
/// firmware sends, hashed.
class PatternCan {
 public:
  void start_tick(std::uint32_t k) {
    k_ = k;
    next_ = 0;
  }
  const can::Frame* receive(std::size_t& bus) {
    if (next_ == robot::kNumJoints) return nullptr;
    const std::size_t j = next_++;
    frame_ = can::encode(can::ServoFeedback{static_cast<std::uint8_t>(j), can::kServoEnabled, angle_counts(j, k_), 0, 0}, tx_[j]);
    bus = 0;
    return &frame_;
  }
  void send(std::size_t bus, const can::Frame& f) {
    const auto b = static_cast<std::uint32_t>(bus);  // size_t differs between host and MCU
    hash.add(&b, sizeof b);
    hash.add(&f.id, sizeof f.id);
    hash.add(f.data.data(), f.len);
  }
  Hash hash;

 private:
  std::uint32_t k_ = 0;
  std::size_t next_ = 0;
  can::Frame frame_{};
  std::array<can::E2eSender, robot::kNumJoints> tx_{};
};

/// The firmware's objects, in static storage as a firmware holds them (the stack keeps frames
/// only): the runner as the firmware image has it, and a fixed-point controller beside it.
struct Firmware {
  core::FirmwareRunner<float> runner{core::FirmwareNodeConfig{}, core::BusWiring{}, core::ControllerConfig{}, core::Gait::kTripod,
                                     policy_data::kNet, policy_data::kMapping};
  core::Controller<Q7_24> fixed{core::ControllerConfig{}, core::Gait::kTripod};
  PatternCan can;
};

/// `ticks` control ticks of both number types on `fw` (fresh); `mark` is called around them
/// (for the MCU's timer).
template <class Mark>
Result run(Firmware& fw, std::uint32_t ticks, Mark&& mark) {
  Hash qh;
  auto& [runner, fixed, can] = fw;
  const core::CpgInput<Q7_24> qinput = tripod_input<Q7_24>();
  core::JointSensors<Q7_24> qs{};
  constexpr std::int32_t kAngleLsbRaw = Q7_24::from_double(can::kAngleLsb_rad).raw();  // the wire's LSB in Q7.24
  mark(true);
  for (std::uint32_t k = 0; k < ticks; ++k) {
    can.start_tick(k);
    runner.step(can);
    can.hash.add(runner.law().policy()->action().data(), sizeof runner.law().policy()->action());
    can.hash.add(runner.output().q_ref_rad.data(), sizeof runner.output().q_ref_rad);
    for (std::size_t j = 0; j < robot::kNumJoints; ++j) qs.q_rad[j] = Q7_24::from_raw(static_cast<std::int32_t>(angle_counts(j, k)) * kAngleLsbRaw);
    const auto& qo = fixed.tick(qs, qinput);
    for (const Q7_24& t : qo.tau_Nm) {
      const std::int32_t raw = t.raw();
      qh.add(&raw, sizeof raw);
    }
  }
  mark(false);
  return {can.hash.h, qh.h};
}

}  // namespace boogie::mcu_test
