#include "boogie/train/export.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <thread>

#include "boogie/train/episode.hpp"

namespace boogie::train {

namespace {

constexpr double kActivationMargin = 2.0;  // activation scales hold twice the largest seen
constexpr int kMaxExponent = 24;

/// Largest |activation| of each hidden layer over `obs`.
std::vector<double> hidden_maxima(const Mlp& net, const std::vector<std::vector<double>>& obs) {
  std::vector<double> maxima(net.layers() - 1, 0.0);
  for (const std::vector<double>& o : obs) {
    Vector h = Eigen::Map<const Vector>(o.data(), static_cast<Eigen::Index>(o.size()));
    for (std::size_t l = 0; l + 1 < net.layers(); ++l) {
      h = (net.weights()[l] * h + net.biases()[l]).cwiseMax(0.0);
      maxima[l] = std::max(maxima[l], h.maxCoeff());
    }
  }
  return maxima;
}

/// The exponent e of a scale 2^e that holds `max_abs` × the margin within `limit`.
int activation_exponent(double max_abs, double limit) {
  if (!(max_abs > 0.0)) return kMaxExponent;
  return std::clamp(static_cast<int>(std::floor(std::log2(limit / (kActivationMargin * max_abs)))), 0, kMaxExponent);
}

std::vector<int> activation_exponents(const Mlp& net, const std::vector<std::vector<double>>& calibration, double limit) {
  std::vector<int> e{static_cast<int>(std::lround(std::log2(limit + 1.0)))};  // the observation in [−1, 1]: Q15 (or Q7)
  for (double m : hidden_maxima(net, calibration)) e.push_back(activation_exponent(m, limit));
  return e;
}

}  // namespace

std::vector<std::vector<double>> rollout_observations(const Policy& p, int episodes, std::uint64_t seed, int threads) {
  std::vector<std::vector<std::vector<double>>> per_episode(static_cast<std::size_t>(std::max(0, episodes)));
  const env::EnvConfig config = policy_preset(p);
  const int n = std::clamp(threads, 1, std::max(1, episodes));
  std::vector<std::thread> pool;
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(n));
  for (int t = 0; t < n; ++t) {
    pool.emplace_back([&, t] {
      try {
        env::Env e(config);
        for (int k = t; k < episodes; k += n) {
          auto& out = per_episode[static_cast<std::size_t>(k)];
          play_episode(e, p.actor, seed + static_cast<std::uint64_t>(k), {},
                       [&](const std::vector<double>& obs, const std::vector<double>&, const env::StepResult&, const std::vector<double>&) { out.push_back(obs); });
        }
      } catch (...) {
        errors[static_cast<std::size_t>(t)] = std::current_exception();
      }
    });
  }
  for (std::thread& th : pool) th.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  std::vector<std::vector<double>> all;
  for (auto& ep : per_episode) all.insert(all.end(), ep.begin(), ep.end());
  return all;
}

fw::QuantisedPolicy quantise_policy(const Policy& p, const std::vector<std::vector<double>>& calibration) {
  const env::EnvConfig config = policy_preset(p);
  if (config.observation != env::Observation::kFirmware) {
    throw std::invalid_argument("the policy (preset " + p.preset +
                                ") observes the trunk's position and velocity, which the firmware does not receive: only a policy of the default preset can be exported");
  }
  if (calibration.empty()) throw std::invalid_argument("no calibration observations");
  const Mlp& net = p.actor;
  const std::vector<int> e = activation_exponents(net, calibration, 32767.0);
  fw::QuantisedPolicy q;
  q.mapping = config.action_mapping();
  for (std::size_t l = 0; l < net.layers(); ++l) {
    const Matrix& w = net.weights()[l];
    const Vector& b = net.biases()[l];
    const bool last = l + 1 == net.layers();
    fw::QuantisedLayer layer;
    layer.rows = static_cast<std::uint16_t>(w.rows());
    layer.cols = static_cast<std::uint16_t>(w.cols());
    layer.stride = static_cast<std::uint16_t>((static_cast<std::size_t>(w.cols()) + core::kPolicyStrideMultiple - 1) / core::kPolicyStrideMultiple * core::kPolicyStrideMultiple);
    layer.weights.assign(core::q15_weight_count(layer.rows, layer.stride), 0);
    for (Eigen::Index r = 0; r < w.rows(); ++r) {
      const double max_w = w.row(r).cwiseAbs().maxCoeff();
      // The finest scale 2^f at which the row's weights fit int16 and its accumulator cannot
      // overflow for any input (every input at ±32767 with its weight's sign).
      int f = max_w > 0.0 ? static_cast<int>(std::floor(std::log2(32767.0 / max_w))) : kMaxExponent;
      f = std::min(f, kMaxExponent);
      std::vector<std::int16_t> row(layer.stride, 0);
      std::int64_t bias_q = 0;
      for (;; --f) {
        std::int64_t bound = 0;
        for (Eigen::Index c = 0; c < w.cols(); ++c) {
          const double v = std::ldexp(w(r, c), f);
          row[static_cast<std::size_t>(c)] = static_cast<std::int16_t>(std::clamp<double>(std::nearbyint(v), -32767.0, 32767.0));
          bound += std::abs(static_cast<std::int64_t>(row[static_cast<std::size_t>(c)])) * 32767;
        }
        bias_q = std::llround(std::ldexp(b(r), f + e[l]));
        if (bound + std::abs(bias_q) < (std::int64_t{1} << 31) - 1) break;
        if (f < -kMaxExponent) throw std::invalid_argument("layer " + std::to_string(l + 1) + " cannot be quantised without overflow");
      }
      for (std::size_t c = 0; c < layer.stride; ++c) layer.weights[core::q15_weight_index(layer.stride, static_cast<std::size_t>(r), c)] = row[c];
      layer.bias.push_back(static_cast<std::int32_t>(bias_q));
      if (last) {
        layer.out_scale.push_back(static_cast<float>(std::ldexp(1.0, -(f + e[l]))));
      } else {
        const int shift = f + e[l] - e[l + 1];
        if (shift < -15 || shift > 31) throw std::invalid_argument("layer " + std::to_string(l + 1) + " needs a shift beyond the firmware's range");
        layer.shift.push_back(static_cast<std::int8_t>(shift));
      }
    }
    q.layers.push_back(std::move(layer));
  }
  if (const std::string fault = q.check(); !fault.empty()) throw std::invalid_argument("the quantised policy " + fault);
  return q;
}

double simulated_max_action_error(const Policy& p, const std::vector<std::vector<double>>& calibration,
                                  const std::vector<std::vector<double>>& obs, int weight_bits, int activation_bits) {
  const Mlp& net = p.actor;
  const double wlim = std::ldexp(1.0, weight_bits - 1) - 1.0;
  const double alim = std::ldexp(1.0, activation_bits - 1) - 1.0;
  const std::vector<int> e = activation_exponents(net, calibration, alim);
  std::vector<Matrix> wq;
  for (std::size_t l = 0; l < net.layers(); ++l) {
    Matrix w = net.weights()[l];
    for (Eigen::Index r = 0; r < w.rows(); ++r) {
      const double m = w.row(r).cwiseAbs().maxCoeff();
      const int f = m > 0.0 ? static_cast<int>(std::floor(std::log2(wlim / m))) : kMaxExponent;
      for (Eigen::Index c = 0; c < w.cols(); ++c) w(r, c) = std::ldexp(std::nearbyint(std::ldexp(w(r, c), f)), -f);
    }
    wq.push_back(w);
  }
  const auto fake = [&](double v, int exponent, double lo) { return std::ldexp(std::clamp(std::nearbyint(std::ldexp(v, exponent)), lo, alim), -exponent); };
  double worst = 0.0;
  for (const std::vector<double>& o : obs) {
    Vector h(static_cast<Eigen::Index>(o.size()));
    for (std::size_t i = 0; i < o.size(); ++i) h(static_cast<Eigen::Index>(i)) = fake(o[i], e[0], -alim);
    for (std::size_t l = 0; l < net.layers(); ++l) {
      Vector z = wq[l] * h + net.biases()[l];
      if (l + 1 < net.layers()) {
        for (Eigen::Index i = 0; i < z.size(); ++i) z(i) = fake(std::max(0.0, z(i)), e[l + 1], 0.0);
      } else {
        z = z.array().tanh();
      }
      h = z;
    }
    const std::vector<double> ref = p.act(o);
    for (std::size_t i = 0; i < ref.size(); ++i) worst = std::max(worst, std::abs(ref[i] - h(static_cast<Eigen::Index>(i))));
  }
  return worst;
}

double max_action_error(const Policy& p, const fw::QuantisedPolicy& q, const std::vector<std::vector<double>>& obs) {
  const core::NetView<std::int16_t> view = q.view();
  core::PolicyNet<std::int16_t> net(view);
  double worst = 0.0;
  std::vector<float> of;
  for (const std::vector<double>& o : obs) {
    of.assign(o.begin(), o.end());
    const auto& a = net.infer(of.data());
    const std::vector<double> ref = p.act(o);
    for (std::size_t i = 0; i < ref.size(); ++i) worst = std::max(worst, std::abs(ref[i] - static_cast<double>(a[i])));
  }
  return worst;
}

namespace {

std::string hex_float(float v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%af", static_cast<double>(v));
  return buf;
}

template <class T>
std::string array_text(const std::vector<T>& v, std::size_t per_line) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i % per_line == 0) s += "\n    ";
    if constexpr (std::is_same_v<T, float>) {
      s += hex_float(v[i]);
    } else {
      s += std::to_string(static_cast<long long>(v[i]));
    }
    s += i + 1 < v.size() ? ", " : "";
  }
  return s;
}

}  // namespace

std::string policy_header(const fw::QuantisedPolicy& q, const std::string& ns, const std::string& origin) {
  std::string s = "// Generated by `boogie export` from " + origin + ". Do not edit: export again.\n";
  s += "// The quantised policy as constexpr data for the MCU image (firmware/core/policy_net.hpp); the\n";
  s += "// weights in the int16 kernel's blocks of rows (core::q15_weight_index).\n";
  s += "#pragma once\n\n#include <cstdint>\n\n#include \"boogie/core/policy_io.hpp\"\n#include \"boogie/core/policy_net.hpp\"\n\n";
  s += "namespace " + ns + " {\n\n";
  for (std::size_t l = 0; l < q.layers.size(); ++l) {
    const fw::QuantisedLayer& L = q.layers[l];
    const std::string n = std::to_string(l);
    s += "alignas(8) inline constexpr std::int16_t kWeights" + n + "[] = {" + array_text(L.weights, 16) + "};\n";
    s += "inline constexpr std::int32_t kBias" + n + "[] = {" + array_text(L.bias, 8) + "};\n";
    if (!L.shift.empty()) s += "inline constexpr std::int8_t kShift" + n + "[] = {" + array_text(L.shift, 16) + "};\n";
    if (!L.out_scale.empty()) s += "inline constexpr float kOutScale" + n + "[] = {" + array_text(L.out_scale, 4) + "};\n";
    s += "\n";
  }
  s += "inline constexpr boogie::core::NetView<std::int16_t> kNet = {" + std::to_string(q.layers.size()) + ", {{\n";
  for (std::size_t l = 0; l < q.layers.size(); ++l) {
    const fw::QuantisedLayer& L = q.layers[l];
    const std::string n = std::to_string(l);
    s += "    {" + std::to_string(L.rows) + ", " + std::to_string(L.cols) + ", " + std::to_string(L.stride) + ", kWeights" + n + ", kBias" + n + ", " +
         (L.shift.empty() ? "nullptr" : "kShift" + n) + ", " + (L.out_scale.empty() ? "nullptr" : "kOutScale" + n) + "},\n";
  }
  s += "}}};\n";
  s += "static_assert(kNet.fits() && kNet.accumulators_bounded());\n\n";
  const core::ActionMapping& m = q.mapping;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "inline constexpr boogie::core::ActionMapping kMapping = {boogie::core::ActionSpace::%s, %s, %a, %a, %a, %a, %a, %a, %a, %u};\n",
                m.space == core::ActionSpace::kTripodCommand ? "kTripodCommand" : m.space == core::ActionSpace::kTripod ? "kTripod" : "kFull", m.residual ? "true" : "false", m.mu_nominal, m.mu_span, m.mu_max,
                m.theta_nominal_rad, m.theta_span_rad, m.theta_max_rad, m.smoothing, static_cast<unsigned>(m.period_ticks));
  s += buf;
  s += "\n}  // namespace " + ns + "\n";
  return s;
}

}  // namespace boogie::train
