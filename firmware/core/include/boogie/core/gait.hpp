// Gaits of the body layer (thesis 3.1, table 3.1): duty factor β and each leg's touchdown offset.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "boogie/common/robot.hpp"

namespace boogie::core {

enum class Gait : std::uint8_t { kTripod, kRipple, kWave };

inline constexpr std::array<Gait, 3> kAllGaits{Gait::kTripod, Gait::kRipple, Gait::kWave};

/// A gait as a pattern in time. Leg i sets down (starts stance: coxa x at its maximum)
/// touchdown_offset_cycles[i] of a period after leg 1; leg 1's offset is 0. Each value is in [0, 1).
struct GaitPattern {
  double duty_factor;  ///< β in (0, 1): stance fraction of the period
  std::array<double, robot::kNumLegs> touchdown_offset_cycles;
};

/// The intended patterns (thesis 3.1.1-3.1.3), legs in order 1..6:
/// - tripod: 1, 3, 5 against 2, 4, 6;
/// - ripple: 1&4, then 5, then 3&6, then 2, a quarter period apart;
/// - wave: 4, 5, 6, 3, 2, 1, a sixth apart (given here relative to leg 1).
/// Contralateral pairs (1-6, 2-5, 3-4) are half a period apart in all three.
constexpr GaitPattern gait_pattern(Gait gait) {
  switch (gait) {
    case Gait::kTripod: return {0.5, {0.0, 0.5, 0.0, 0.5, 0.0, 0.5}};
    case Gait::kRipple: return {0.75, {0.0, 0.75, 0.5, 0.0, 0.25, 0.5}};
    case Gait::kWave: return {5.0 / 6.0, {0.0, 5.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0, 2.0 / 6.0, 3.0 / 6.0}};
  }
  return {0.5, {}};
}

constexpr std::string_view gait_name(Gait gait) {
  switch (gait) {
    case Gait::kTripod: return "tripod";
    case Gait::kRipple: return "ripple";
    case Gait::kWave: return "wave";
  }
  return "?";
}

/// Parses "tripod", "ripple" or "wave". Returns false (and leaves `out` alone) otherwise.
constexpr bool parse_gait(std::string_view name, Gait& out) {
  for (Gait g : kAllGaits) {
    if (gait_name(g) == name) {
      out = g;
      return true;
    }
  }
  return false;
}

/// The body layer's coupling graph (thesis fig. 3.9), in the column order of table 3.1:
/// edge e couples legs from[e] and to[e] (indices 0..5); table 3.1 gives θ_from^to.
struct BodyEdge {
  std::size_t from;
  std::size_t to;
};
inline constexpr std::size_t kNumBodyEdges = 7;
inline constexpr std::array<BodyEdge, kNumBodyEdges> kBodyEdges{{
    {0, 5}, {0, 1}, {5, 4}, {1, 4}, {1, 2}, {3, 4}, {2, 3}}};
/// Index of the edge 4-5 in kBodyEdges, whose printed lag has the opposite sign (see below).
inline constexpr std::size_t kEdge45 = 5;

/// Table 3.1 exactly as printed [rad], per gait, in kBodyEdges order.
/// It equals 2π(ψ_from − ψ_to) of gait_pattern() on six edges; θ_4^5 has the opposite sign, and
/// ripple and wave lock only with θ_4^5 = −π/2 and −π/3 (docs/ARCHITECTURE.md, "CPG").
constexpr std::array<double, kNumBodyEdges> thesis_table_3_1_rad(Gait gait) {
  constexpr double kPi = robot::kPi;
  switch (gait) {
    case Gait::kTripod: return {kPi, kPi, kPi, kPi, kPi, kPi, kPi};
    case Gait::kRipple: return {kPi, kPi / 2, kPi / 2, kPi, kPi / 2, kPi / 2, kPi};
    case Gait::kWave: return {kPi, kPi / 3, kPi / 3, kPi, kPi / 3, kPi / 3, kPi};
  }
  return {};
}

}  // namespace boogie::core
