// Leg kinematics of Boogie, defined once for the firmware and the simulator.
//
// How the thesis' geometry is read (docs/ARCHITECTURE.md, "Geometry"):
// - The hip joint sits on its hexagon vertex, in the trunk's mid-plane. Its axis is vertical in the
//   leg frame (x radially out, z up): +z for right legs, −z for left legs, so hip > 0 swings every
//   foot towards body-forward.
// - The coxa leaves the hip rising at δ_tc = π/6 above the trunk plane (thesis 2.1.2; the
//   arachnid leg of fig. 2.1a rises from the body). It turns with the hip.
// - Knee and ankle axes are horizontal, perpendicular to the coxa's vertical plane. At knee = 0
//   the femur is horizontal (the thesis' validation IK, section 5.3, takes the femur's height as
//   L_f·sin φ2); knee > 0 raises it. The tibia's elevation is knee + ankle, so at knee = 0,
//   ankle = −90° the tibia points straight down.
// - The foot is a sphere of radius kFootRadius_m centred on the tibia's end.
#pragma once

#include <cstddef>

#include "boogie/common/math.hpp"
#include "boogie/common/robot.hpp"

namespace boogie::kinematics {

template <Scalar T>
struct Vec3 {
  T x{};
  T y{};
  T z{};
};

/// −1 for left legs (hip axis −z), +1 for right legs.
constexpr int hip_axis_sign(std::size_t leg) { return robot::is_left(leg) ? -1 : 1; }

/// Joint positions of one leg in its leg frame [m], origin at the hip.
template <Scalar T>
struct LegPoints {
  Vec3<T> knee;   ///< end of the coxa
  Vec3<T> ankle;  ///< end of the femur
  Vec3<T> foot;   ///< end of the tibia: the foot sphere's centre
};

/// Forward kinematics in the leg frame for hip, knee, ankle angles [rad].
template <Scalar T>
LegPoints<T> leg_points(std::size_t leg, T hip_rad, T knee_rad, T ankle_rad) {
  const auto yaw = math::sin_cos(from_int<T>(hip_axis_sign(leg)) * hip_rad);
  const auto femur = math::sin_cos(knee_rad);
  const auto tibia = math::sin_cos(knee_rad + ankle_rad);
  const auto radial = [&](T r, T z) { return Vec3<T>{r * yaw.cos, r * yaw.sin, z}; };
  constexpr T kCoxaRadial = lit<T>(robot::kCoxaLength_m * 0.86602540378443865);  // cos δ_tc
  constexpr T kCoxaRise = lit<T>(robot::kCoxaLength_m * 0.5);                      // sin δ_tc
  const T knee_r = kCoxaRadial;
  const T knee_z = kCoxaRise;
  const T ankle_r = knee_r + lit<T>(robot::kFemurLength_m) * femur.cos;
  const T ankle_z = knee_z + lit<T>(robot::kFemurLength_m) * femur.sin;
  const T foot_r = ankle_r + lit<T>(robot::kTibiaLength_m) * tibia.cos;
  const T foot_z = ankle_z + lit<T>(robot::kTibiaLength_m) * tibia.sin;
  return {radial(knee_r, knee_z), radial(ankle_r, ankle_z), radial(foot_r, foot_z)};
}

/// A leg-frame point in the body frame: rotate by the mount angle, move to the hexagon vertex.
inline Vec3<double> leg_to_body(std::size_t leg, const Vec3<double>& p) {
  const auto m = math::sin_cos(robot::mount_angle_rad(leg));
  const double r = robot::kTrunkOuterRadius_m;
  return {r * m.cos + m.cos * p.x - m.sin * p.y, r * m.sin + m.sin * p.x + m.cos * p.y, p.z};
}

/// Ankle angle [rad] that puts the foot sphere's lowest point `drop_m` below the hip for the given
/// knee angle (the validation gait's IK, thesis 5.3). Of the two solutions it takes the one inside
/// the ankle range nearest −90°; if the height is out of reach the tibia points straight down.
template <Scalar T>
T ankle_for_drop(T knee_rad, T drop_m) {
  constexpr T kReach = lit<T>(robot::kTibiaLength_m + robot::kFootRadius_m);
  const T knee_z = lit<T>(robot::kCoxaLength_m * 0.5);
  // Tibia elevation a with  knee_z + L_f·sin(knee) + (L_t + R)·sin(a) = −drop.
  const T s = (-drop_m - knee_z - lit<T>(robot::kFemurLength_m) * math::sin_cos(knee_rad).sin) / kReach;
  const T outward = math::asin(s);                     // in [−π/2, π/2]
  const T inward = lit<T>(-math::kPi) - outward;        // mirror about straight down
  const T lo = lit<T>(robot::kAnkleRange.min_rad);
  const T hi = lit<T>(robot::kAnkleRange.max_rad);
  const T a_out = outward - knee_rad;
  const T a_in = inward - knee_rad;
  const bool out_ok = !(a_out < lo) && !(hi < a_out);
  const bool in_ok = !(a_in < lo) && !(hi < a_in);
  constexpr T kDown = lit<T>(-0.5 * math::kPi);
  if (out_ok && in_ok) return abs(a_out - kDown) < abs(a_in - kDown) ? a_out : a_in;
  if (out_ok) return a_out;
  if (in_ok) return a_in;
  return clamp(kDown - knee_rad, lo, hi);
}

}  // namespace boogie::kinematics
