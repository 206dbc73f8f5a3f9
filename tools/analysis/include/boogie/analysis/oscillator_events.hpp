// Measuring what a CPG does, from the outside: extremes of each oscillator's output x, and from
// them periods, phase lags and duty factors. Desktop code (tests, `boogie cpg`); it allocates.
#pragma once

#include <cstddef>
#include <vector>

namespace boogie::analysis {

/// Times of the maxima (stance onset) and minima (swing onset) of one signal, each refined by a
/// parabola through the three samples around it.
///
/// A run of equal samples counts as one sample, at the run's first time: a signal sampled faster
/// than it is computed (the controller's CPG steps every cpg_ticks_per_step-th tick and holds its
/// state in between) is a staircase, and each stair would otherwise be taken for an extreme.
class ExtremaDetector {
 public:
  /// Feed samples in time order (any step; the samples of one run of equal values may repeat).
  void add(double t_s, double x);

  const std::vector<double>& maxima_s() const { return maxima_s_; }
  const std::vector<double>& minima_s() const { return minima_s_; }

 private:
  double t_[3]{};
  double x_[3]{};
  std::size_t n_ = 0;
  std::vector<double> maxima_s_;
  std::vector<double> minima_s_;
};

/// The first event at or after t_s, or a negative value when there is none.
double first_at_or_after(const std::vector<double>& events_s, double t_s);

/// Wraps a fraction of a cycle into [-1/2, 1/2).
double wrap_half(double cycles);

struct LagSample {
  double at_s;         ///< the reference's stance onset that starts this cycle
  double period_s;     ///< the reference's cycle length
  double lag_cycles;   ///< when `other` sets down after `reference`, as a fraction in [0, 1)
};

/// Per cycle of `reference`: how far behind it `other` sets down (its next maximum).
std::vector<LagSample> lags(const std::vector<double>& reference_maxima_s, const std::vector<double>& other_maxima_s);

/// Fraction of each full cycle spent descending (maximum to the next minimum), averaged over the
/// cycles that start at or after from_s. Negative when there is no full cycle.
double duty_factor(const ExtremaDetector& d, double from_s);

}  // namespace boogie::analysis

namespace boogie::analysis {

/// How well a set of oscillators holds a wanted pattern of touchdown offsets (cycles after
/// oscillator 0), measured per cycle of oscillator 0.
struct LockReport {
  double worst_error_deg = 360.0;  ///< worst |lag error| over cycles starting at or after `after_s`
  double locked_at_s = -1.0;       ///< start of the first cycle from which every later one is within tol; <0: never
  int cycles_checked = 0;
};

LockReport measure_lock(const std::vector<const ExtremaDetector*>& oscillators, const std::vector<double>& wanted_offset_cycles,
                        double after_s, double tolerance_deg);

}  // namespace boogie::analysis
