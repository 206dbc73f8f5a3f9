#include "cpg_trace.hpp"

#include <cstdio>
#include <random>

#include "boogie/analysis/oscillator_events.hpp"

namespace boogie::cli {

namespace {

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

template <class T>
std::vector<CpgSample> run_typed(const CpgRunSpec& spec) {
  using P = typename core::Controller<T>::CpgT;
  core::Controller<T> controller(spec.config, spec.gait);
  core::CpgInput<T> input{from_double<T>(spec.mu), {}};
  for (T& theta : input.theta_hk_rad) theta = from_double<T>(spec.theta_hk_rad);
  controller.reset(input);
  std::mt19937_64 rng(spec.seed);
  for (std::size_t i = 0; i < robot::kNumJoints; ++i) {
    controller.cpg().set_state(i, {P{}, from_double<P>(uniform(rng, -1.0, 1.0))});
  }
  const double dt = 1.0 / spec.config.rate_hz;
  const auto ticks = static_cast<std::size_t>(spec.duration_s * spec.config.rate_hz + 0.5);
  std::vector<CpgSample> trace;
  trace.reserve(ticks);
  core::JointSensors<T> sensors{};
  for (std::size_t n = 0; n < ticks; ++n) {
    const auto& out = controller.tick(sensors, input);
    sensors.q_rad = out.q_ref_rad;  // ideal joints: the network alone
    CpgSample s{static_cast<double>(n + 1) * dt, {}, {}, {}};
    for (std::size_t i = 0; i < robot::kNumJoints; ++i) {
      s.x[i] = to_double(controller.cpg().states()[i].x);
      s.y[i] = to_double(controller.cpg().states()[i].y);
      s.q_ref_rad[i] = to_double(out.q_ref_rad[i]);
    }
    trace.push_back(s);
  }
  return trace;
}

}  // namespace

std::vector<CpgSample> run_cpg(const CpgRunSpec& spec) {
  return spec.number == NumberType::kFixed ? run_typed<Q7_24>(spec) : run_typed<float>(spec);
}

CpgSummary summarise(const std::vector<CpgSample>& trace, core::Gait gait) {
  CpgSummary summary;
  if (trace.empty()) return summary;
  std::array<analysis::ExtremaDetector, robot::kNumLegs> hips;
  for (const CpgSample& s : trace) {
    for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) hips[leg].add(s.t_s, s.x[robot::joint_index(leg, robot::Joint::kHip)]);
  }
  const double half_s = 0.5 * trace.back().t_s;
  std::vector<const analysis::ExtremaDetector*> refs;
  for (const auto& h : hips) refs.push_back(&h);
  const auto pattern = core::gait_pattern(gait);
  const std::vector<double> wanted(pattern.touchdown_offset_cycles.begin(), pattern.touchdown_offset_cycles.end());
  const auto lock = analysis::measure_lock(refs, wanted, half_s, 3.0);
  summary.worst_lag_error_deg = lock.cycles_checked > 0 ? lock.worst_error_deg : 360.0;
  summary.locked_at_s = lock.locked_at_s;
  for (std::size_t leg = 0; leg < robot::kNumLegs; ++leg) {
    const auto lags = analysis::lags(hips[0].maxima_s(), hips[leg].maxima_s());
    summary.lag_cycles[leg] = lags.empty() ? -1.0 : lags.back().lag_cycles;
    summary.duty_factor[leg] = analysis::duty_factor(hips[leg], half_s);
  }
  return summary;
}

std::string joint_name(std::size_t joint_index) {
  static constexpr const char* kJoint[] = {"hip", "knee", "ankle"};
  // Built with += : GCC 12 warns falsely (-Wrestrict) on a chain of string operator+.
  std::string name = "L";
  name += std::to_string(joint_index / robot::kJointsPerLeg + 1);
  name += '_';
  name += kJoint[joint_index % robot::kJointsPerLeg];
  return name;
}

std::string to_csv(const std::vector<CpgSample>& trace) {
  std::string out = "t_s";
  for (std::size_t i = 0; i < robot::kNumJoints; ++i) out += ",x_" + joint_name(i) + ",y_" + joint_name(i);
  for (std::size_t i = 0; i < robot::kNumJoints; ++i) out += ",q_ref_" + joint_name(i) + "_rad";
  out += '\n';
  out.reserve(trace.size() * 56 * 11);
  char buf[32];
  for (const CpgSample& s : trace) {
    std::snprintf(buf, sizeof buf, "%.4f", s.t_s);
    out += buf;
    for (std::size_t i = 0; i < robot::kNumJoints; ++i) {
      std::snprintf(buf, sizeof buf, ",%.7g,%.7g", s.x[i], s.y[i]);
      out += buf;
    }
    for (std::size_t i = 0; i < robot::kNumJoints; ++i) {
      std::snprintf(buf, sizeof buf, ",%.7g", s.q_ref_rad[i]);
      out += buf;
    }
    out += '\n';
  }
  return out;
}

}  // namespace boogie::cli
