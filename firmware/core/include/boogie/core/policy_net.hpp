// The trained policy's network, inference only: fully connected layers, ReLU between them, tanh
// on the output (the actor of tools/train). One source for both number types:
//  - W = float: float weights and activations;
//  - W = std::int16_t: the deployed form. Weights int16 with a power-of-two scale per row,
//    activations int16 (the observation in Q15), int32 accumulation, requantised between layers
//    by a rounding right shift; the output rows' accumulators are scaled to float for the tanh.
//    Integer arithmetic up to the tanh, so the host and the MCU agree bit for bit. `boogie
//    export` chooses the scales so that no accumulator can overflow (every row's
//    Σ|w|·32767 + |bias| < 2^31), whatever the input.
//
// The network lives in constant data the runner only points at (NetView): the MCU's generated
// header, or the blob the Linux port loaded. The runner's buffers are fixed-size members; no
// heap. The work can be spread over ticks: run(max_rows) computes at most that many rows.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "boogie/common/math.hpp"

#if defined(__ARM_FEATURE_SIMD32) && __ARM_FEATURE_SIMD32
#include <arm_acle.h>
#endif

namespace boogie::core {

inline constexpr std::size_t kMaxPolicyLayers = 4;
inline constexpr std::size_t kMaxPolicyWidth = 128;  ///< widest layer, inputs padded included
inline constexpr std::size_t kMaxPolicyActions = 8;
/// Layer strides are whole multiples of this (the int16 kernel takes 8 inputs a turn).
inline constexpr std::size_t kPolicyStrideMultiple = 8;

/// One layer y = f(W·x + b), W of rows × cols stored row by row with `stride` >= cols entries
/// (a multiple of kPolicyStrideMultiple; the padding is zero).
template <class W>
struct LayerView {
  std::uint16_t rows = 0;
  std::uint16_t cols = 0;
  std::uint16_t stride = 0;
  const W* weights = nullptr;
  /// float: the biases. int16: the biases at the accumulator's scale.
  const std::conditional_t<std::is_same_v<W, float>, float, std::int32_t>* bias = nullptr;
  /// int16 hidden layers: per row, the right shift from the accumulator to the next layer's
  /// activation scale. Unused for float.
  const std::int8_t* shift = nullptr;
  /// int16 output layer: per row, the accumulator's scale (a power of two). Unused for float.
  const float* out_scale = nullptr;
};

template <class W>
struct NetView {
  std::uint8_t layers = 0;
  std::array<LayerView<W>, kMaxPolicyLayers> layer{};

  constexpr std::size_t inputs() const { return layers == 0 ? 0 : layer[0].cols; }
  constexpr std::size_t outputs() const { return layers == 0 ? 0 : layer[layers - 1].rows; }
  constexpr std::size_t rows_total() const {
    std::size_t n = 0;
    for (std::size_t l = 0; l < layers; ++l) n += layer[l].rows;
    return n;
  }
  constexpr std::size_t macs() const {
    std::size_t n = 0;
    for (std::size_t l = 0; l < layers; ++l) n += static_cast<std::size_t>(layer[l].rows) * layer[l].cols;
    return n;
  }
  /// Sizes within the runner's buffers, strides even and covering the columns, every pointer set.
  constexpr bool fits() const {
    if (layers == 0 || layers > kMaxPolicyLayers) return false;
    for (std::size_t l = 0; l < layers; ++l) {
      const LayerView<W>& v = layer[l];
      if (v.rows == 0 || v.rows > kMaxPolicyWidth || v.cols == 0 || v.stride < v.cols || v.stride > kMaxPolicyWidth || v.stride % kPolicyStrideMultiple != 0) return false;
      if (l > 0 && v.cols != layer[l - 1].rows) return false;
      // Pointers are checked at run time only: GCC's sanitizers make a static array's address
      // compared with null a non-constant (and a constant-evaluated null would not compile).
      if (std::is_constant_evaluated()) continue;
      if (v.weights == nullptr || v.bias == nullptr) return false;
      if constexpr (std::is_same_v<W, std::int16_t>) {
        if (l + 1 < layers && v.shift == nullptr) return false;
        if (l + 1 == layers && v.out_scale == nullptr) return false;
      }
    }
    return layer[layers - 1].rows <= kMaxPolicyActions;
  }
  /// int16: no row's accumulator can overflow, whatever the input (Σ|w|·32767 + |bias| < 2^31).
  constexpr bool accumulators_bounded() const {
    if constexpr (std::is_same_v<W, std::int16_t>) {
      for (std::size_t l = 0; l < layers; ++l) {
        const LayerView<W>& v = layer[l];
        for (std::size_t r = 0; r < v.rows; ++r) {
          std::int64_t bound = v.bias[r] < 0 ? -std::int64_t{v.bias[r]} : std::int64_t{v.bias[r]};
          for (std::size_t c = 0; c < v.stride; ++c) {
            const std::int16_t w = v.weights[r * v.stride + c];
            bound += (w < 0 ? -std::int64_t{w} : std::int64_t{w}) * 32767;
          }
          if (bound >= (std::int64_t{1} << 31)) return false;
        }
      }
    }
    return true;
  }
};

namespace detail {

inline constexpr std::size_t kRowBlock = 4;  ///< rows one step() computes

/// Σ w[i]·x[i] over n entries (n a multiple of 8; w and x word-aligned), in int32. The exporter's
/// bound keeps the sum from overflowing, so the order of the additions does not matter.
inline std::int32_t dot_q15(const std::int16_t* w, const std::int16_t* x, std::size_t n) {
#if defined(__ARM_FEATURE_SIMD32) && __ARM_FEATURE_SIMD32 && defined(__thumb2__)
  // Written in assembly because GCC's loop (at -Os and -O2 alike) reloads and recomputes its
  // pointers: 2.1 instructions per multiply-accumulate. Here: 16 inputs a turn in 14
  // instructions (four 4-word LDMs, eight SMLADs, the count), then 8 more if n says so. Debian
  // packages no CMSIS-NN, whose kernels do the same.
  std::int32_t acc = 0;
  std::size_t turns = 0;
  __asm__ volatile(
      "lsrs %[turns], %[n], #4\n\t"
      "beq 2f\n"
      "1:\n\t"
      "ldmia %[x]!, {r4, r5, r6, r8}\n\t"
      "ldmia %[w]!, {r9, r10, r11, r12}\n\t"
      "smlad %[acc], r9, r4, %[acc]\n\t"
      "smlad %[acc], r10, r5, %[acc]\n\t"
      "smlad %[acc], r11, r6, %[acc]\n\t"
      "smlad %[acc], r12, r8, %[acc]\n\t"
      "ldmia %[x]!, {r4, r5, r6, r8}\n\t"
      "ldmia %[w]!, {r9, r10, r11, r12}\n\t"
      "smlad %[acc], r9, r4, %[acc]\n\t"
      "smlad %[acc], r10, r5, %[acc]\n\t"
      "smlad %[acc], r11, r6, %[acc]\n\t"
      "smlad %[acc], r12, r8, %[acc]\n\t"
      "subs %[turns], %[turns], #1\n\t"
      "bne 1b\n"
      "2:\n\t"
      "tst %[n], #8\n\t"
      "beq 3f\n\t"
      "ldmia %[x]!, {r4, r5, r6, r8}\n\t"
      "ldmia %[w]!, {r9, r10, r11, r12}\n\t"
      "smlad %[acc], r9, r4, %[acc]\n\t"
      "smlad %[acc], r10, r5, %[acc]\n\t"
      "smlad %[acc], r11, r6, %[acc]\n\t"
      "smlad %[acc], r12, r8, %[acc]\n"
      "3:"
      : [acc] "+r"(acc), [x] "+r"(x), [w] "+r"(w), [turns] "=&r"(turns)
      : [n] "r"(n)
      : "r4", "r5", "r6", "r8", "r9", "r10", "r11", "r12", "cc", "memory");
  return acc;
#else
  std::int32_t acc = 0;
  for (std::size_t i = 0; i < n; ++i) acc += static_cast<std::int32_t>(w[i]) * static_cast<std::int32_t>(x[i]);
  return acc;
#endif
}

/// acc·2^-shift rounded half up, saturated to [0, 32767] (ReLU included). A negative shift
/// scales up. In 32 bits: (⌊acc / 2^(shift−1)⌋ + 1) / 2 rounds without the overflow that adding
/// 2^(shift−1) first could cause.
constexpr std::int16_t requantise_relu(std::int32_t acc, std::int8_t shift) {
  if (acc <= 0) return 0;
  std::int32_t v = acc;
  if (shift > 0) {
    v = ((v >> (shift - 1)) + 1) >> 1;
  } else if (shift < 0) {
    return static_cast<std::int16_t>(v > (32767 >> -shift) ? 32767 : v << -shift);
  }
  return static_cast<std::int16_t>(v > 32767 ? 32767 : v);
}

}  // namespace detail

/// tanh(x) = 2σ(2x) − 1 with the core's σ.
template <Scalar T>
constexpr T tanh(T x) {
  return lit<T>(2.0) * math::sigmoid(lit<T>(2.0) * x) - lit<T>(1.0);
}

/// An observation element in [−1, 1] as Q15: v·2^15 truncated toward zero (one VCVT on the
/// MCU), saturated to ±32767; NaN gives 0.
constexpr std::int16_t to_q15(float v) {
  if (!(v == v)) return 0;
  const float s = v * 32768.0f;
  if (s >= 32767.0f) return 32767;
  if (s <= -32767.0f) return -32767;
  return static_cast<std::int16_t>(static_cast<std::int32_t>(s));
}

template <class W>
class PolicyNet {
 public:
  static_assert(std::is_same_v<W, float> || std::is_same_v<W, std::int16_t>, "float or int16 weights");

  /// `net` must fit() (the caller checks once: the blob loader, or a static_assert on the header).
  explicit PolicyNet(const NetView<W>& net) : net_(net) {}

  /// Starts an inference on `obs` (net.inputs() values in [−1, 1]).
  void begin(const float* obs) {
    const LayerView<W>& first = net_.layer[0];
    for (std::size_t i = 0; i < first.stride; ++i) {
      const float v = i < first.cols ? obs[i] : 0.0f;
      if constexpr (std::is_same_v<W, float>) {
        in_[i] = v;
      } else {
        in_[i] = to_q15(v);
      }
    }
    layer_ = 0;
    row_ = 0;
    done_ = false;
  }

  /// Computes rows until at least `max_rows` are done (blocks of kRowBlock may run past it by
  /// less than a block) or the outputs are ready; true once they are.
  bool run(std::size_t max_rows) {
    for (std::size_t n = 0; n < max_rows && !done_;) n += step();
    return done_;
  }

  /// Runs begin() and every row at once.
  const std::array<float, kMaxPolicyActions>& infer(const float* obs) {
    begin(obs);
    run(net_.rows_total());
    return out_;
  }

  bool done() const { return done_; }
  /// The actions in [−1, 1], once done().
  const std::array<float, kMaxPolicyActions>& output() const { return out_; }
  const NetView<W>& net() const { return net_; }

 private:
  /// Computes the next block of rows (kRowBlock, or what is left of the layer; one for float);
  /// returns how many.
  std::size_t step() {
    const LayerView<W>& v = net_.layer[layer_];
    const bool last = layer_ + 1 == net_.layers;
    std::size_t rows = 1;
    if constexpr (std::is_same_v<W, float>) {
      const W* w = v.weights + static_cast<std::size_t>(row_) * v.stride;
      float acc = v.bias[row_];
      for (std::size_t i = 0; i < v.cols; ++i) acc += w[i] * in_[i];
      if (last) {
        out_[row_] = tanh(acc);
      } else {
        out_next_[row_] = acc > 0.0f ? acc : 0.0f;
      }
    } else {
      const std::size_t left = static_cast<std::size_t>(v.rows - row_);
      rows = left < detail::kRowBlock ? left : detail::kRowBlock;
      const std::size_t stride = v.stride;
      const std::int16_t* w = v.weights + row_ * stride;
      const std::int16_t* x = in_.data();
      const std::int32_t* bias = v.bias + row_;
      if (last) {
        for (std::size_t k = 0; k < rows; ++k) {
          out_[row_ + k] = tanh(static_cast<float>(bias[k] + detail::dot_q15(w + k * stride, x, stride)) * v.out_scale[row_ + k]);
        }
      } else {
        const std::int8_t* shift = v.shift + row_;
        std::int16_t* y = out_next_.data() + row_;
        for (std::size_t k = 0; k < rows; ++k, w += stride) y[k] = detail::requantise_relu(bias[k] + detail::dot_q15(w, x, stride), shift[k]);
      }
    }
    row_ = static_cast<std::uint16_t>(row_ + rows);
    if (row_ < v.rows) return rows;
    row_ = 0;
    if (last) {
      done_ = true;
      return rows;
    }
    ++layer_;
    const LayerView<W>& next = net_.layer[layer_];
    for (std::size_t i = 0; i < next.stride; ++i) in_[i] = i < next.cols ? out_next_[i] : W{};
    return rows;
  }

  NetView<W> net_;
  alignas(8) std::array<W, kMaxPolicyWidth> in_{};
  std::array<W, kMaxPolicyWidth> out_next_{};
  std::array<float, kMaxPolicyActions> out_{};
  std::size_t layer_ = 0;
  std::uint16_t row_ = 0;
  bool done_ = false;
};

}  // namespace boogie::core
