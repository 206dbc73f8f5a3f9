// The robot description matches the thesis (tables 2.1, 2.2) and its own conventions.
#include <cmath>

#include <gtest/gtest.h>

#include "boogie/common/robot.hpp"

namespace boogie::robot {
namespace {

TEST(Robot, LegsSitOnTheHexagonCounterClockwiseFromLeftFront) {
  EXPECT_NEAR(mount_angle_rad(0), M_PI / 6, 1e-12);        // 1 left front
  EXPECT_NEAR(mount_angle_rad(1), M_PI / 2, 1e-12);        // 2 left middle
  EXPECT_NEAR(mount_angle_rad(3), 7 * M_PI / 6, 1e-12);    // 4 right rear
  EXPECT_NEAR(mount_angle_rad(5), 11 * M_PI / 6, 1e-12);   // 6 right front
  for (std::size_t leg = 0; leg < kNumLegs; ++leg) {
    EXPECT_EQ(is_left(leg), std::sin(mount_angle_rad(leg)) > 0.0) << leg_number(leg);
    // Contralateral partners mirror each other across body x.
    EXPECT_NEAR(std::cos(mount_angle_rad(leg)), std::cos(mount_angle_rad(contralateral(leg))), 1e-12);
    EXPECT_NEAR(std::sin(mount_angle_rad(leg)), -std::sin(mount_angle_rad(contralateral(leg))), 1e-12);
  }
  EXPECT_EQ(leg_number(contralateral(0)), 6);
  EXPECT_EQ(leg_number(contralateral(1)), 5);
  EXPECT_EQ(leg_number(contralateral(2)), 4);
}

TEST(Robot, DimensionsRangesAndLimitsAreTheThesis) {
  EXPECT_DOUBLE_EQ(kCoxaLength_m, 0.03);
  EXPECT_DOUBLE_EQ(kFemurLength_m, 0.12);
  EXPECT_DOUBLE_EQ(kTibiaLength_m, 0.09);
  EXPECT_NEAR(kHipRange.min_rad, -M_PI / 4, 1e-12);
  EXPECT_NEAR(kHipRange.max_rad, M_PI / 4, 1e-12);
  EXPECT_NEAR(kKneeRange.max_rad, M_PI / 6, 1e-12);
  EXPECT_NEAR(kAnkleRange.min_rad, -2 * M_PI / 3, 1e-12);
  EXPECT_NEAR(kAnkleRange.max_rad, -M_PI / 3, 1e-12);
  EXPECT_NEAR(kCoxaInclination_rad, M_PI / 6, 1e-12);
  EXPECT_DOUBLE_EQ(kServoTorqueLimit_Nm, 10.0);
  EXPECT_EQ(joint_index(2, Joint::kAnkle), 8U);
  static_assert(kNumJoints == 18);
}

}  // namespace
}  // namespace boogie::robot
