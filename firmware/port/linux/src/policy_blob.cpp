#include "boogie/fw/policy_blob.hpp"

#include <zlib.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace boogie::fw {

namespace {

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
  template <class T>
  void put_array(const std::vector<T>& v) {
    for (const T& e : v) put(e);
    pad();
  }
  void pad() {
    while (bytes.size() % 4 != 0) bytes.push_back(0);
  }
  std::vector<std::uint8_t> bytes;
};

class Reader {
 public:
  Reader(const std::vector<std::uint8_t>& b, std::size_t end, const std::string& what) : bytes_(b), end_(end), what_(what) {}
  template <class T>
  T get() {
    if (end_ - at_ < sizeof(T)) fail("is shorter than its layer sizes say (truncated?)");
    T v;
    std::memcpy(&v, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  template <class T>
  std::vector<T> get_array(std::size_t n) {
    if ((end_ - at_) / sizeof(T) < n) fail("is shorter than its layer sizes say (truncated?)");
    std::vector<T> v(n);
    if (n > 0) std::memcpy(v.data(), bytes_.data() + at_, n * sizeof(T));  // an empty vector's data() may be null: memcpy(null, .., 0) is UB
    at_ += n * sizeof(T);
    at_ = std::min(end_, (at_ + 3) / 4 * 4);
    return v;
  }
  [[noreturn]] void fail(const std::string& fault) const { throw std::runtime_error(what_ + ": " + fault); }
  std::size_t at() const { return at_; }

 private:
  const std::vector<std::uint8_t>& bytes_;
  std::size_t end_;
  const std::string& what_;
  std::size_t at_ = 0;
};

std::uint32_t crc32_of(const std::uint8_t* p, std::size_t n) {
  return static_cast<std::uint32_t>(::crc32(::crc32(0L, Z_NULL, 0), p, static_cast<uInt>(n)));
}

}  // namespace

core::NetView<std::int16_t> QuantisedPolicy::view() const {
  core::NetView<std::int16_t> v;
  v.layers = static_cast<std::uint8_t>(std::min(layers.size(), core::kMaxPolicyLayers));
  for (std::size_t l = 0; l < v.layers; ++l) {
    const QuantisedLayer& q = layers[l];
    v.layer[l] = {q.rows, q.cols, q.stride, q.weights.data(), q.bias.data(), q.shift.empty() ? nullptr : q.shift.data(),
                  q.out_scale.empty() ? nullptr : q.out_scale.data()};
  }
  return v;
}

std::string QuantisedPolicy::check() const {
  if (layers.empty() || layers.size() > core::kMaxPolicyLayers) return "has " + std::to_string(layers.size()) + " layers (1.." + std::to_string(core::kMaxPolicyLayers) + ")";
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const QuantisedLayer& q = layers[l];
    const bool last = l + 1 == layers.size();
    if (q.weights.size() != core::q15_weight_count(q.rows, q.stride) || q.bias.size() != q.rows ||
        (last ? q.out_scale.size() != q.rows : q.shift.size() != q.rows)) {
      return "layer " + std::to_string(l + 1) + " has arrays of the wrong length";
    }
  }
  if (!view().fits()) return "has a network wider than the firmware's buffers (" + std::to_string(core::kMaxPolicyWidth) + " inputs or rows, " + std::to_string(core::kMaxPolicyActions) + " actions) or strides not a multiple of " + std::to_string(core::kPolicyStrideMultiple) + "";
  if (view().inputs() != core::observation_size(mapping.space) || view().outputs() != core::action_size(mapping.space)) {
    return "has a network for " + std::to_string(view().inputs()) + " observations and " + std::to_string(view().outputs()) +
           " actions; the firmware observes " + std::to_string(core::observation_size(mapping.space)) + " and acts with " +
           std::to_string(core::action_size(mapping.space));
  }
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const QuantisedLayer& q = layers[l];
    // The padding rows of the last block (the kernel computes them too) must be zero.
    for (std::size_t r = 0; r < core::q15_weight_count(q.rows, 1); ++r) {
      for (std::size_t c = 0; c < q.stride; ++c) {
        if ((r >= q.rows || c >= q.cols) && q.weights[core::q15_weight_index(q.stride, r, c)] != 0) return "layer " + std::to_string(l + 1) + " has weights in its padding";
      }
    }
    for (std::size_t r = 0; r < q.rows; ++r) {
      // The accumulator's worst case: every input at full scale with the weight's sign.
      std::int64_t bound = std::abs(static_cast<std::int64_t>(q.bias[r]));
      for (std::size_t c = 0; c < q.stride; ++c) bound += std::abs(static_cast<std::int64_t>(q.weights[core::q15_weight_index(q.stride, r, c)])) * 32767;
      if (bound >= (std::int64_t{1} << 31)) return "layer " + std::to_string(l + 1) + " row " + std::to_string(r + 1) + " can overflow its 32-bit accumulator";
      if (l + 1 < layers.size() && (q.shift[r] < -15 || q.shift[r] > 31)) return "layer " + std::to_string(l + 1) + " has a shift out of range";
      if (l + 1 == layers.size() && !(std::isfinite(q.out_scale[r]) && q.out_scale[r] > 0.0f)) return "has an output scale that is not a positive number";
    }
  }
  const core::ActionMapping& m = mapping;
  const double fields[] = {m.mu_nominal, m.mu_span, m.mu_max, m.theta_nominal_rad, m.theta_span_rad, m.theta_max_rad, m.smoothing};
  for (double f : fields) {
    if (!std::isfinite(f)) return "has an action mapping that is not finite";
  }
  if (!(m.smoothing > 0.0 && m.smoothing <= 1.0) || m.period_ticks == 0) return "has an action smoothing outside (0, 1] or a zero period";
  return {};
}

std::vector<std::uint8_t> encode_policy_blob(const QuantisedPolicy& p) {
  if (const std::string fault = p.check(); !fault.empty()) throw std::invalid_argument("policy " + fault);
  Writer w;
  for (int i = 0; i < 8; ++i) w.put(static_cast<std::uint8_t>(kPolicyBlobMagic[i]));
  w.put(kPolicyBlobVersion);
  const core::ActionMapping& m = p.mapping;
  w.put(static_cast<std::uint8_t>(p.layers.size()));
  w.put(static_cast<std::uint8_t>(m.space));
  w.put(static_cast<std::uint8_t>(m.residual ? 1 : 0));
  w.put(kObservationLayout);
  w.put(m.period_ticks);
  w.put(std::uint16_t{0});
  for (double f : {m.mu_nominal, m.mu_span, m.mu_max, m.theta_nominal_rad, m.theta_span_rad, m.theta_max_rad, m.smoothing}) {
    w.put(static_cast<float>(f));
  }
  for (const QuantisedLayer& q : p.layers) {
    w.put(q.rows);
    w.put(q.cols);
    w.put(q.stride);
    w.put(std::uint16_t{0});
  }
  for (std::size_t l = 0; l < p.layers.size(); ++l) {
    const QuantisedLayer& q = p.layers[l];
    w.put_array(q.bias);
    if (l + 1 < p.layers.size()) {
      w.put_array(q.shift);
    } else {
      w.put_array(q.out_scale);
    }
    w.put_array(q.weights);
  }
  w.put(crc32_of(w.bytes.data(), w.bytes.size()));
  return w.bytes;
}

QuantisedPolicy decode_policy_blob(const std::vector<std::uint8_t>& bytes, const std::string& what) {
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kPolicyBlobMagic, 8) != 0) {
    throw std::runtime_error(what + ": not an exported policy (no BOOGIEQN magic; `boogie export` writes one)");
  }
  if (bytes.size() < 16) throw std::runtime_error(what + ": truncated (" + std::to_string(bytes.size()) + " bytes)");
  std::uint32_t version = 0;
  std::memcpy(&version, bytes.data() + 8, 4);
  if (version != kPolicyBlobVersion) {
    throw std::runtime_error(what + ": version " + std::to_string(version) + ", this firmware reads version " + std::to_string(kPolicyBlobVersion));
  }
  std::uint32_t crc = 0;
  std::memcpy(&crc, bytes.data() + bytes.size() - 4, 4);
  if (crc != crc32_of(bytes.data(), bytes.size() - 4)) throw std::runtime_error(what + ": CRC-32 mismatch (corrupt or truncated)");
  Reader r(bytes, bytes.size() - 4, what);
  r.get_array<std::uint8_t>(12);  // magic and version, checked above
  QuantisedPolicy p;
  const auto layers = r.get<std::uint8_t>();
  const auto space = r.get<std::uint8_t>();
  const auto residual = r.get<std::uint8_t>();
  const auto layout = r.get<std::uint8_t>();
  if (space > static_cast<std::uint8_t>(core::ActionSpace::kTripod)) r.fail("has an unknown action space " + std::to_string(space));
  if (layout != kObservationLayout) r.fail("observes layout " + std::to_string(layout) + ", the firmware builds layout " + std::to_string(kObservationLayout));
  if (layers == 0 || layers > core::kMaxPolicyLayers) r.fail("has " + std::to_string(layers) + " layers (1.." + std::to_string(core::kMaxPolicyLayers) + ")");
  core::ActionMapping& m = p.mapping;
  m.space = static_cast<core::ActionSpace>(space);
  m.residual = residual != 0;
  m.period_ticks = r.get<std::uint16_t>();
  r.get<std::uint16_t>();
  for (double* f : {&m.mu_nominal, &m.mu_span, &m.mu_max, &m.theta_nominal_rad, &m.theta_span_rad, &m.theta_max_rad, &m.smoothing}) {
    *f = static_cast<double>(r.get<float>());
  }
  p.layers.resize(layers);
  for (QuantisedLayer& q : p.layers) {
    q.rows = r.get<std::uint16_t>();
    q.cols = r.get<std::uint16_t>();
    q.stride = r.get<std::uint16_t>();
    r.get<std::uint16_t>();
    if (q.rows == 0 || q.rows > core::kMaxPolicyWidth || q.stride > core::kMaxPolicyWidth || q.cols > q.stride) {
      r.fail("has a layer of " + std::to_string(q.rows) + " × " + std::to_string(q.cols) + " (stride " + std::to_string(q.stride) +
             "), beyond the firmware's " + std::to_string(core::kMaxPolicyWidth));
    }
  }
  for (std::size_t l = 0; l < p.layers.size(); ++l) {
    QuantisedLayer& q = p.layers[l];
    q.bias = r.get_array<std::int32_t>(q.rows);
    if (l + 1 < p.layers.size()) {
      q.shift = r.get_array<std::int8_t>(q.rows);
    } else {
      q.out_scale = r.get_array<float>(q.rows);
    }
    q.weights = r.get_array<std::int16_t>(core::q15_weight_count(q.rows, q.stride));
  }
  if (r.at() != bytes.size() - 4) r.fail("is " + std::to_string(bytes.size()) + " bytes, its layer sizes say " + std::to_string(r.at() + 4));
  if (const std::string fault = p.check(); !fault.empty()) r.fail(fault);
  return p;
}

QuantisedPolicy load_policy_blob(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot read it");
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  return decode_policy_blob(bytes, path.string());
}

}  // namespace boogie::fw
