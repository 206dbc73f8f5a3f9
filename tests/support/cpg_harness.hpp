// Test harness: runs a Cpg and measures its lags with the analysis library.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "boogie/analysis/oscillator_events.hpp"
#include "boogie/common/robot.hpp"
#include "boogie/core/cpg.hpp"

namespace boogie::test {

/// Uniform in [lo, hi) from the raw bits of a seeded mt19937_64 (same on every platform).
inline double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

/// Extremes of all 18 oscillators of a running Cpg.
struct CpgRecording {
  std::array<analysis::ExtremaDetector, robot::kNumJoints> osc;

  template <class T>
  void add(double t_s, const core::Cpg<T>& cpg) {
    for (std::size_t i = 0; i < robot::kNumJoints; ++i) osc[i].add(t_s, to_double(cpg.states()[i].x));
  }
  /// The six coxa oscillators.
  std::vector<const analysis::ExtremaDetector*> hips() const {
    std::vector<const analysis::ExtremaDetector*> v;
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) v.push_back(&osc[robot::joint_index(leg, robot::Joint::kHip)]);
    return v;
  }
};

inline std::vector<double> wanted_offsets(core::Gait gait) {
  const auto p = core::gait_pattern(gait);
  return {p.touchdown_offset_cycles.begin(), p.touchdown_offset_cycles.end()};
}

/// Every oscillator at x = 0 and y uniform in [-1, 1] (thesis 3.2.4), or x too when `random_x`.
template <class T>
void randomise(core::Cpg<T>& cpg, std::uint64_t seed, bool random_x) {
  std::mt19937_64 rng(seed);
  for (std::size_t i = 0; i < robot::kNumJoints; ++i) {
    const double x = random_x ? uniform(rng, -1.0, 1.0) : 0.0;
    cpg.set_state(i, {from_double<T>(x), from_double<T>(uniform(rng, -1.0, 1.0))});
  }
}

}  // namespace boogie::test
