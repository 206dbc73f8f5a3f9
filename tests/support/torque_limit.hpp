// The ±10 N·m servo limit, checked where a broken one would show. The plant clamps what it
// applies, and the wire's encoder clamps what it sends, so WalkSummary::max_abs_torque_Nm cannot
// pass the limit whatever the firmware computes. These checks read instead the controller's
// torques before quantisation, and every command frame the servos accepted.
#pragma once

#include <cstdint>
#include <string>

#include <gtest/gtest.h>

#include "boogie/common/can/frame.hpp"
#include "boogie/common/can/protocol.hpp"
#include "boogie/common/robot.hpp"
#include "boogie/walk/walk.hpp"

namespace boogie::test {

/// Both places within the limit; `what` names the run in a failure.
inline void expect_torque_within_limit(const walk::WalkSummary& s, const std::string& what = {}) {
  const double limit = robot::kServoTorqueLimit_Nm;
  if (s.max_abs_controller_torque_Nm) {
    EXPECT_LE(*s.max_abs_controller_torque_Nm, limit) << "controller torque before quantisation beyond the limit " << what;
  } else {
    ADD_FAILURE() << "no controller torque recorded (the firmware is not in this process) " << what;
  }
  EXPECT_LE(s.max_abs_command_torque_Nm, limit) << "command frame torque beyond the limit " << what;
}

/// Test seam (fw::TestSeam::frames): joint `joint_in_leg` of a leg command frame made to carry
/// `counts` [kTorqueLsb_Nm], its CRC made right again (sequence counter kept), so that the
/// servos accept it.
inline void set_command_torque(can::Frame& f, std::size_t joint_in_leg, std::int16_t counts) {
  can::detail::put_i16(f, 2 + 2 * joint_in_leg, counts);
  f.data[0] = can::e2e_crc(f, can::protection_id(f.id));
}

}  // namespace boogie::test
