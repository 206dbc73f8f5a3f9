// Boogie's robot description: the one definition of numbering, geometry, joint ranges and limits,
// shared by the firmware and the simulator (thesis ch. 2, tables 2.1 and 5.1).
//
// Frames and signs (used everywhere, see docs/ARCHITECTURE.md):
// - Body frame: x forward, y left, z up, origin at the trunk's centre of gravity.
// - Legs are numbered counter-clockwise seen from above, starting at the left front:
//   1 left front, 2 left middle, 3 left rear, 4 right rear, 5 right middle, 6 right front.
//   In code a leg is an index 0..5 (leg number minus one).
// - Leg i sits on the hexagon vertex at mount angle 30° + 60°·i about body z; its leg frame has
//   x pointing radially outward (thesis 5.1).
// - Hip angle > 0 swings the foot towards body-forward on both sides (the thesis gets this by
//   pointing the left legs' hip axes down, fig. 5.2a). Knee angle > 0 raises the femur. Ankle angle
//   is the tibia's angle to the femur; more negative folds the tibia under.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace boogie::robot {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;

inline constexpr std::size_t kNumLegs = 6;
inline constexpr std::size_t kJointsPerLeg = 3;
inline constexpr std::size_t kNumJoints = kNumLegs * kJointsPerLeg;

/// A joint's place in its leg. Joint index in an 18-array: leg * kJointsPerLeg + Joint.
enum class Joint : std::uint8_t { kHip = 0, kKnee = 1, kAnkle = 2 };

constexpr std::size_t joint_index(std::size_t leg, Joint joint) {
  return leg * kJointsPerLeg + static_cast<std::size_t>(joint);
}

/// Leg number as printed in the thesis (1..6) of a leg index (0..5).
constexpr int leg_number(std::size_t leg) { return static_cast<int>(leg) + 1; }

/// Contralateral partner: 1-6, 2-5, 3-4.
constexpr std::size_t contralateral(std::size_t leg) { return kNumLegs - 1 - leg; }

constexpr bool is_left(std::size_t leg) { return leg < 3; }

/// Mount angle of a leg about body z [rad], measured from body x towards body y.
constexpr double mount_angle_rad(std::size_t leg) {
  return (30.0 + 60.0 * static_cast<double>(leg)) * kDegToRad;
}

// Trunk (thesis 2.1.1, 5.1).
inline constexpr double kTrunkOuterRadius_m = 0.15;
inline constexpr double kTrunkHeight_m = 0.01;
inline constexpr double kAluminiumDensity_kg_m3 = 2700.0;

// Segments (table 2.1) and their cross-section (5.2).
inline constexpr double kCoxaLength_m = 0.03;
inline constexpr double kFemurLength_m = 0.12;
inline constexpr double kTibiaLength_m = 0.09;
inline constexpr double kSegmentRadius_m = 0.01;
inline constexpr double kFootRadius_m = 0.008;  // hemisphere, 0.8 R_leg (fig. 5.7a)

/// Angle between the coxa axis and the trunk plane, δ_tc (thesis 2.1.2).
inline constexpr double kCoxaInclination_rad = kPi / 6.0;

/// Inclusive angle range of a joint [rad].
struct JointRange {
  double min_rad;
  double max_rad;
  constexpr double span_rad() const { return max_rad - min_rad; }
  constexpr double mid_rad() const { return 0.5 * (min_rad + max_rad); }
  constexpr bool contains(double q_rad) const { return q_rad >= min_rad && q_rad <= max_rad; }
};

inline constexpr JointRange kHipRange{-45.0 * kDegToRad, 45.0 * kDegToRad};
inline constexpr JointRange kKneeRange{0.0, 30.0 * kDegToRad};
inline constexpr JointRange kAnkleRange{-120.0 * kDegToRad, -60.0 * kDegToRad};

constexpr JointRange joint_range(Joint joint) {
  switch (joint) {
    case Joint::kHip: return kHipRange;
    case Joint::kKnee: return kKneeRange;
    case Joint::kAnkle: return kAnkleRange;
  }
  return kHipRange;
}

/// Gravity presets [m/s²]: the worlds the robot is meant for. The controller is tuned on earth and
/// scaled to the others (core::for_gravity).
inline constexpr double kEarthGravity_mps2 = 9.80665;
inline constexpr double kMarsGravity_mps2 = 3.721;
inline constexpr double kMoonGravity_mps2 = 1.62;

/// Servo torque limit [N·m], symmetric: every command lies in [-kServoTorqueLimit_Nm, +...].
inline constexpr double kServoTorqueLimit_Nm = 10.0;

}  // namespace boogie::robot
