// The same closed sequence on the host and on the MCU, hashed: servo feedback frames (angles from
// a fixed integer pattern, as the servos would send them) go through the firmware's CAN node
// (E2E, supervisor) into the shipped policy (int16, policies/default_policy.hpp) and the float
// controller, whose six leg-command frames, joint targets and the policy's actions are hashed
// every tick; the fixed-point controller runs on the same angles. Integers and the
// core only: no double, no libc, so the two builds must agree bit for bit.
#pragma once

#include <cstdint>
#include <cstring>

#include "boogie/common/can/protocol.hpp"
#include "boogie/core/controller.hpp"
#include "boogie/core/firmware_node.hpp"
#include "boogie/core/policy_runner.hpp"
#include "default_policy.hpp"

namespace boogie::mcu_test {

/// FNV-1a, 32 bit.
struct Hash {
  std::uint32_t h = 2166136261U;
  void add(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 16777619U;
  }
};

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

/// The firmware's objects, in static storage as a firmware holds them (the stack keeps frames only).
struct Firmware {
  core::FirmwareNode<float> node{};
  core::PolicyRunner<std::int16_t, float> policy{policy_data::kNet, policy_data::kMapping};
  core::Controller<float> controller{core::ControllerConfig{}, core::Gait::kTripod};
  core::Controller<Q7_24> fixed{core::ControllerConfig{}, core::Gait::kTripod};
};

/// `ticks` control ticks of both number types on `fw` (fresh); `mark` is called around them
/// (for the MCU's timer).
template <class Mark>
Result run(Firmware& fw, std::uint32_t ticks, Mark&& mark) {
  Hash fh, qh;
  auto& [node, policy, controller, fixed] = fw;
  const core::CpgInput<Q7_24> qinput = tripod_input<Q7_24>();
  std::array<can::E2eSender, robot::kNumJoints> tx{};
  core::JointSensors<Q7_24> qs{};
  constexpr std::int32_t kAngleLsbRaw = Q7_24::from_double(can::kAngleLsb_rad).raw();  // the wire's LSB in Q7.24
  mark(true);
  for (std::uint32_t k = 0; k < ticks; ++k) {
    for (std::size_t j = 0; j < robot::kNumJoints; ++j) {
      const std::int16_t a = angle_counts(j, k);
      node.on_frame(can::encode(can::ServoFeedback{static_cast<std::uint8_t>(j), can::kServoEnabled, a, 0, 0}, tx[j]), 0, k);
      qs.q_rad[j] = Q7_24::from_raw(static_cast<std::int32_t>(a) * kAngleLsbRaw);
    }
    node.supervise(k);
    const auto& out = controller.tick(node.sensors(), policy.tick(k, node.sensors(), node.body()));
    fh.add(policy.action().data(), sizeof policy.action());
    for (const can::Frame& f : node.commands(out.tau_Nm)) {
      fh.add(&f.id, sizeof f.id);
      fh.add(f.data.data(), f.len);
    }
    fh.add(out.q_ref_rad.data(), sizeof out.q_ref_rad);
    const auto& qo = fixed.tick(qs, qinput);
    for (const Q7_24& t : qo.tau_Nm) {
      const std::int32_t raw = t.raw();
      qh.add(&raw, sizeof raw);
    }
  }
  mark(false);
  return {fh.h, qh.h};
}

}  // namespace boogie::mcu_test
