#include "boogie/analysis/oscillator_events.hpp"

#include <algorithm>
#include <cmath>

namespace boogie::analysis {

void ExtremaDetector::add(double t_s, double x) {
  if (n_ > 0 && x == x_[2]) return;  // the same stair: one sample at its first time
  t_[0] = t_[1];
  x_[0] = x_[1];
  t_[1] = t_[2];
  x_[1] = x_[2];
  t_[2] = t_s;
  x_[2] = x;
  if (++n_ < 3) return;
  const bool is_max = x_[1] > x_[0] && x_[1] > x_[2];
  const bool is_min = x_[1] < x_[0] && x_[1] < x_[2];
  if (!is_max && !is_min) return;
  // Vertex of the parabola through the three samples (any spacing), kept between the outer two.
  const double a = t_[1] - t_[0];
  const double b = t_[1] - t_[2];
  const double den = a * (x_[1] - x_[2]) - b * (x_[1] - x_[0]);
  const double offset = den != 0.0 ? 0.5 * (a * a * (x_[1] - x_[2]) - b * b * (x_[1] - x_[0])) / den : 0.0;
  const double t = std::clamp(t_[1] - offset, t_[0], t_[2]);
  (is_max ? maxima_s_ : minima_s_).push_back(t);
}

double first_at_or_after(const std::vector<double>& events_s, double t_s) {
  const auto it = std::lower_bound(events_s.begin(), events_s.end(), t_s);
  return it == events_s.end() ? -1.0 : *it;
}

double wrap_half(double cycles) { return cycles - std::floor(cycles + 0.5); }

std::vector<LagSample> lags(const std::vector<double>& reference_maxima_s, const std::vector<double>& other_maxima_s) {
  std::vector<LagSample> out;
  for (std::size_t k = 0; k + 1 < reference_maxima_s.size(); ++k) {
    const double t0 = reference_maxima_s[k];
    const double period = reference_maxima_s[k + 1] - t0;
    const double t_other = first_at_or_after(other_maxima_s, t0 - 1e-9);
    if (t_other < 0.0 || period <= 0.0) break;
    double lag = (t_other - t0) / period;
    lag -= std::floor(lag);
    out.push_back({t0, period, lag});
  }
  return out;
}

double duty_factor(const ExtremaDetector& d, double from_s) {
  double sum = 0.0;
  int cycles = 0;
  const auto& maxima = d.maxima_s();
  for (std::size_t k = 0; k + 1 < maxima.size(); ++k) {
    if (maxima[k] < from_s) continue;
    const double t_min = first_at_or_after(d.minima_s(), maxima[k]);
    if (t_min < 0.0 || t_min > maxima[k + 1]) continue;
    sum += (t_min - maxima[k]) / (maxima[k + 1] - maxima[k]);
    ++cycles;
  }
  return cycles > 0 ? sum / cycles : -1.0;
}

}  // namespace boogie::analysis

namespace boogie::analysis {

LockReport measure_lock(const std::vector<const ExtremaDetector*>& oscillators, const std::vector<double>& wanted_offset_cycles,
                        double after_s, double tolerance_deg) {
  LockReport report;
  const auto& reference = oscillators.front()->maxima_s();
  // error[k]: worst over oscillators in reference cycle k.
  std::vector<double> error_deg;
  std::vector<double> at_s;
  for (std::size_t i = 0; i < oscillators.size(); ++i) {
    const auto samples = lags(reference, oscillators[i]->maxima_s());
    if (error_deg.empty() || samples.size() < error_deg.size()) {
      error_deg.resize(samples.size(), 0.0);
      at_s.resize(samples.size(), 0.0);
    }
    for (std::size_t k = 0; k < error_deg.size(); ++k) {
      at_s[k] = samples[k].at_s;
      error_deg[k] = std::max(error_deg[k], 360.0 * std::abs(wrap_half(samples[k].lag_cycles - wanted_offset_cycles[i])));
    }
  }
  double worst = 0.0;
  for (std::size_t k = 0; k < error_deg.size(); ++k) {
    if (at_s[k] < after_s) continue;
    worst = std::max(worst, error_deg[k]);
    ++report.cycles_checked;
  }
  if (report.cycles_checked > 0) report.worst_error_deg = worst;
  for (std::size_t k = error_deg.size(); k-- > 0;) {
    if (error_deg[k] >= tolerance_deg) break;
    report.locked_at_s = at_s[k];
  }
  return report;
}

}  // namespace boogie::analysis
