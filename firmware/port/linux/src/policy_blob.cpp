#include "boogie/fw/policy_blob.hpp"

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

[[noreturn]] void fail(const std::string& what, const std::string& fault) { throw std::runtime_error(what + ": " + fault); }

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
  w.put(core::crc32(w.bytes.data(), w.bytes.size()));
  return w.bytes;
}

QuantisedPolicy decode_policy_blob(const std::vector<std::uint8_t>& bytes, const std::string& what) {
  core::PolicyBlob blob;
  const core::BlobFault f = core::parse_policy_blob(bytes.data(), bytes.size(), blob);  // a vector's data are aligned
  switch (f.status) {
    case core::BlobStatus::kOk: break;
    case core::BlobStatus::kNotABlob: fail(what, "not an exported policy (no BOOGIEQN magic; `boogie export` writes one)");
    case core::BlobStatus::kTruncated: fail(what, "truncated (" + std::to_string(bytes.size()) + " bytes)");
    case core::BlobStatus::kVersion:
      fail(what, "version " + std::to_string(f.value) + ", this firmware reads version " + std::to_string(kPolicyBlobVersion));
    case core::BlobStatus::kCrc: fail(what, "CRC-32 mismatch (corrupt or truncated)");
    case core::BlobStatus::kSpace: fail(what, "has an unknown action space " + std::to_string(f.value));
    case core::BlobStatus::kLayout:
      fail(what, "observes layout " + std::to_string(f.value) + ", the firmware builds layout " + std::to_string(kObservationLayout));
    case core::BlobStatus::kLayers: fail(what, "has " + std::to_string(f.value) + " layers (1.." + std::to_string(core::kMaxPolicyLayers) + ")");
    case core::BlobStatus::kLayerShape:
      fail(what, "has a layer of " + std::to_string(f.rows) + " × " + std::to_string(f.cols) + " (stride " + std::to_string(f.stride) +
           "), beyond the firmware's " + std::to_string(core::kMaxPolicyWidth));
    case core::BlobStatus::kShort: fail(what, "is shorter than its layer sizes say (truncated?)");
    case core::BlobStatus::kSize: fail(what, "is " + std::to_string(f.value) + " bytes, its layer sizes say " + std::to_string(f.expected));
    case core::BlobStatus::kMisaligned: fail(what, "is not on a 4-byte boundary");
  }
  // Arrays of its own: the blob's bytes need not outlive the policy.
  QuantisedPolicy p;
  p.mapping = blob.mapping;
  for (std::size_t l = 0; l < blob.net.layers; ++l) {
    const core::LayerView<std::int16_t>& v = blob.net.layer[l];
    QuantisedLayer& q = p.layers.emplace_back();
    q.rows = v.rows;
    q.cols = v.cols;
    q.stride = v.stride;
    // Copied as bytes (memcpy): the blob's storage holds bytes, not objects of the arrays' types.
    const auto copy = [](auto& to, const void* from, std::size_t n) {
      to.resize(n);
      if (n > 0) std::memcpy(to.data(), from, n * sizeof(to[0]));
    };
    copy(q.bias, v.bias, v.rows);
    if (v.shift != nullptr) copy(q.shift, v.shift, v.rows);
    if (v.out_scale != nullptr) copy(q.out_scale, v.out_scale, v.rows);
    copy(q.weights, v.weights, core::q15_weight_count(v.rows, v.stride));
  }
  if (const std::string fault = p.check(); !fault.empty()) fail(what, fault);
  return p;
}

QuantisedPolicy load_policy_blob(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot read it");
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  return decode_policy_blob(bytes, path.string());
}

}  // namespace boogie::fw
