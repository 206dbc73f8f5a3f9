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

namespace boogie::core {

inline constexpr std::size_t kMaxPolicyLayers = 4;
inline constexpr std::size_t kMaxPolicyWidth = 128;  ///< widest layer, inputs padded included
inline constexpr std::size_t kMaxPolicyActions = 8;
/// Layer strides are whole multiples of this (the int16 kernel takes 8 inputs a turn).
inline constexpr std::size_t kPolicyStrideMultiple = 8;
/// The int16 kernel computes this many rows at once, each pair of inputs loaded once for all.
inline constexpr std::size_t kPolicyRowBlock = 4;

/// The int16 weights' layout, made for that kernel: the rows in blocks of kPolicyRowBlock (the
/// last block padded with zero rows), each block's weights by chunks of 4 inputs, each chunk the
/// block's 4 rows × 4 inputs, row after row. One pointer then walks a block with 4-word loads.
/// Entries: padded rows × stride.
constexpr std::size_t q15_weight_count(std::size_t rows, std::size_t stride) {
  return (rows + kPolicyRowBlock - 1) / kPolicyRowBlock * kPolicyRowBlock * stride;
}
/// Where the weight of row r, input c is.
constexpr std::size_t q15_weight_index(std::size_t stride, std::size_t r, std::size_t c) {
  return r / kPolicyRowBlock * kPolicyRowBlock * stride + c / 4 * (4 * kPolicyRowBlock) + r % kPolicyRowBlock * 4 + c % 4;
}

/// One layer y = f(W·x + b), W of rows × cols with `stride` >= cols entries a row (a multiple of
/// kPolicyStrideMultiple; the padding is zero). float: stored row by row (rows × stride). int16:
/// in q15_weight_index's blocked layout (q15_weight_count entries).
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
  /// int16: no accumulator can overflow, whatever the input (Σ|w|·32767 + |bias| < 2^31), the
  /// padding rows' included (bias 0): the kernel computes them too.
  constexpr bool accumulators_bounded() const {
    if constexpr (std::is_same_v<W, std::int16_t>) {
      for (std::size_t l = 0; l < layers; ++l) {
        const LayerView<W>& v = layer[l];
        const std::size_t padded = q15_weight_count(v.rows, 1);
        for (std::size_t r = 0; r < padded; ++r) {
          const std::int32_t b = r < v.rows ? v.bias[r] : 0;
          std::int64_t bound = b < 0 ? -std::int64_t{b} : std::int64_t{b};
          for (std::size_t c = 0; c < v.stride; ++c) {
            const std::int16_t w = v.weights[q15_weight_index(v.stride, r, c)];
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

/// A block of 4 rows for dot4_q15: where its sums start, and what becomes of them.
struct Dot4Job {
  const std::int32_t* bias;  ///< the 4 sums' starting values (may be acc)
  /// Non-null: the 4 rows' shifts, every one ≥ 1 (the assembly does only right shifts), and the
  /// outputs go to y[0..3] requantised (requantise_relu). Null: the sums go to acc.
  const std::int8_t* shift;
  std::int16_t* y;
  std::int32_t acc[kPolicyRowBlock];
};

/// acc·2^-shift rounded half up, saturated to [0, 32767] (ReLU included). A negative shift
/// scales up. In 32 bits: (⌊acc / 2^(shift−1)⌋ + 1) / 2 rounds without the overflow that adding
/// 2^(shift−1) first could cause. A right shift needs no test of acc's sign: a non-positive acc
/// rounds to a non-positive v, which the clamp makes 0.
constexpr std::int16_t requantise_relu(std::int32_t acc, std::int8_t shift) {
  std::int32_t v = acc;
  if (shift > 0) {
    v = ((acc >> (shift - 1)) + 1) >> 1;
  } else if (shift < 0) {
    v = acc <= 0 ? 0 : (acc > (32767 >> -shift) ? 32767 : acc << -shift);
  }
  return static_cast<std::int16_t>(v < 0 ? 0 : (v > 32767 ? 32767 : v));
}

#if defined(__ARM_FEATURE_SIMD32) && __ARM_FEATURE_SIMD32 && defined(__thumb2__)
#define BOOGIE_POLICY_DOT4_ASM 1
/// dot4_q15 in assembly (AAPCS: r0 = w, r1 = x, r2 = n, r3 = the job), because GCC's loop (at
/// -Os and -O2 alike) reloads and recomputes its pointers, and inline assembly cannot have the
/// 14 registers this wants (GCC reports impossible constraints): a whole function can. Per 4
/// inputs, one 2-word load of x and two 4-word loads of the 4 rows' weights feed 8 SMLADs: 16
/// multiply-accumulates in 11 instructions. A turn takes 16 inputs, 8 go first if n says so.
/// Then each row's rounding right shift and clamp (6 instructions) and one store of the 4
/// outputs. Debian packages no CMSIS-NN, whose kernels do the same.
[[gnu::naked, gnu::noinline]] inline void dot4_q15_asm(const std::int16_t*, const std::int16_t*, std::size_t, Dot4Job*) {
  static_assert(offsetof(Dot4Job, bias) == 0 && offsetof(Dot4Job, shift) == 4 && offsetof(Dot4Job, y) == 8 && offsetof(Dot4Job, acc) == 12);
  __asm__(
      /* CHUNK: 4 inputs into the 4 rows' sums r4-r7 (x in r1, weights in r0, both advanced) */
      ".macro boogie_q15_chunk\n\t"
      "ldmia r1!, {r8, r9}\n\t"            /* x: 4 inputs */
      "ldmia r0!, {r10, r11, r12, lr}\n\t"  /* rows 0 and 1: their 4 weights each */
      "smlad r4, r10, r8, r4\n\t"
      "smlad r4, r11, r9, r4\n\t"
      "smlad r5, r12, r8, r5\n\t"
      "smlad r5, lr, r9, r5\n\t"
      "ldmia r0!, {r10, r11, r12, lr}\n\t"  /* rows 2 and 3 */
      "smlad r6, r10, r8, r6\n\t"
      "smlad r6, r11, r9, r6\n\t"
      "smlad r7, r12, r8, r7\n\t"
      "smlad r7, lr, r9, r7\n\t"
      ".endm\n\t"
      "push {r4-r11, lr}\n\t"
      "ldr r4, [r3]\n\t"
      "ldm r4, {r4, r5, r6, r7}\n\t"       /* the 4 sums start at the biases */
      "lsrs r2, r2, #4\n\t"                /* turns of 16 inputs; carry: 8 more */
      "bcc 1f\n\t"
      "boogie_q15_chunk\n\t"
      "boogie_q15_chunk\n"
      "1:\n\t"
      "cmp r2, #0\n\t"                     /* (CBZ cannot branch this far) */
      "beq 3f\n"
      "2:\n\t"
      "boogie_q15_chunk\n\t"
      "boogie_q15_chunk\n\t"
      "boogie_q15_chunk\n\t"
      "boogie_q15_chunk\n\t"
      "subs r2, r2, #1\n\t"
      "bne 2b\n"
      "3:\n\t"
      "ldr r0, [r3, #4]\n\t"
      "cbnz r0, 4f\n\t"
      "add r3, r3, #12\n\t"                 /* no shifts: the sums to acc */
      "stm r3, {r4, r5, r6, r7}\n\t"
      "pop {r4-r11, pc}\n"
      "4:\n\t"
      "ldr r0, [r0]\n\t"                    /* the 4 shifts s (unaligned is fine): for each row */
      "sxtb r2, r0\n\t"
      "subs r2, r2, #1\n\t"
      "asr r4, r4, r2\n\t"
      "adds r4, r4, #1\n\t"
      "asrs r4, r4, #1\n\t"
      "usat r4, #15, r4\n\t"
      "sxtb r2, r0, ror #8\n\t"
      "subs r2, r2, #1\n\t"
      "asr r5, r5, r2\n\t"
      "adds r5, r5, #1\n\t"
      "asrs r5, r5, #1\n\t"
      "usat r5, #15, r5\n\t"
      "sxtb r2, r0, ror #16\n\t"
      "subs r2, r2, #1\n\t"
      "asr r6, r6, r2\n\t"
      "adds r6, r6, #1\n\t"
      "asrs r6, r6, #1\n\t"
      "usat r6, #15, r6\n\t"
      "sxtb r2, r0, ror #24\n\t"
      "subs r2, r2, #1\n\t"
      "asr r7, r7, r2\n\t"
      "adds r7, r7, #1\n\t"
      "asrs r7, r7, #1\n\t"
      "usat r7, #15, r7\n\t"
      "ldr r1, [r3, #8]\n\t"               /*   ((acc >> (s - 1)) + 1) >> 1 clamped to [0, 32767] */
      "pkhbt r4, r4, r5, lsl #16\n\t"
      "pkhbt r6, r6, r7, lsl #16\n\t"
      "strd r4, r6, [r1]\n\t"
      "pop {r4-r11, pc}\n\t"
      ".purgem boogie_q15_chunk");
}
#endif

/// One block of 4 rows over n inputs (n a multiple of 8; w the block's weights in
/// q15_weight_index's layout; w, x and job.y word-aligned): the sums b[k] + Σ_i w(k, i)·x[i] in
/// int32, into job.acc or requantised into job.y. The exporter's bound keeps the sums from
/// overflowing, so the order of the additions does not matter: both paths give the same sums.
inline void dot4_q15(const std::int16_t* w, const std::int16_t* x, std::size_t n, Dot4Job& job) {
#ifdef BOOGIE_POLICY_DOT4_ASM
  dot4_q15_asm(w, x, n, &job);
#else
  std::int32_t acc[kPolicyRowBlock];
  for (std::size_t k = 0; k < kPolicyRowBlock; ++k) acc[k] = job.bias[k];  // (job.bias may be job.acc)
  for (std::size_t c = 0; c < n; c += 4, w += 4 * kPolicyRowBlock) {
    for (std::size_t k = 0; k < kPolicyRowBlock; ++k) {
      for (std::size_t j = 0; j < 4; ++j) acc[k] += static_cast<std::int32_t>(w[4 * k + j]) * static_cast<std::int32_t>(x[c + j]);
    }
  }
  for (std::size_t k = 0; k < kPolicyRowBlock; ++k) {
    if (job.shift != nullptr) {
      job.y[k] = requantise_relu(acc[k], job.shift[k]);
    } else {
      job.acc[k] = acc[k];
    }
  }
#endif
}

}  // namespace detail

/// tanh(x) = 2σ(2x) − 1 with the core's σ.
template <Scalar T>
constexpr T tanh(T x) {
  return lit<T>(2.0) * math::sigmoid(lit<T>(2.0) * x) - lit<T>(1.0);
}

/// An observation element in [−1, 1] as Q15: v·2^15 truncated toward zero, saturated to
/// ±32767; NaN gives 0.
constexpr std::int16_t to_q15(float v) {
  if (!(v == v)) return 0;
  const float s = v * 32768.0f;
  if (s >= 32767.0f) return 32767;
  if (s <= -32767.0f) return -32767;
  return static_cast<std::int16_t>(static_cast<std::int32_t>(s));
}

namespace detail {

/// to_q15 of v[0..3] into q[0..3] (v and q word-aligned). With an FPU and the DSP instructions:
/// VCVT to 16-bit fixed point with 15 fraction bits truncates toward zero, saturates to
/// [−32768, 32767] and gives 0 for NaN (the architecture's rules, whatever the rounding mode),
/// as to_q15 does; two saturating negations of each halfword (QSUB16 from 0) then raise −32768
/// to −32767. 14 instructions for the 4, against some 10 an element in C.
[[gnu::always_inline]] inline void to_q15_x4(const float* v, std::int16_t* q) {
#if defined(__ARM_FP) && (__ARM_FP & 4) && defined(__ARM_FEATURE_SIMD32) && __ARM_FEATURE_SIMD32 && defined(__thumb2__)
  std::uint32_t a = 0, b = 0, c = 0, d = 0;
  __asm__ volatile("vldmia %[v], {s0-s3}\n\t"
          "vcvt.s16.f32 s0, s0, #15\n\t"
          "vcvt.s16.f32 s1, s1, #15\n\t"
          "vcvt.s16.f32 s2, s2, #15\n\t"
          "vcvt.s16.f32 s3, s3, #15\n\t"
          "vmov %[a], %[b], s0, s1\n\t"
          "vmov %[c], %[d], s2, s3\n\t"
          "pkhbt %[a], %[a], %[b], lsl #16\n\t"
          "pkhbt %[c], %[c], %[d], lsl #16\n\t"
          "qsub16 %[a], %[zero], %[a]\n\t"
          "qsub16 %[a], %[zero], %[a]\n\t"
          "qsub16 %[c], %[zero], %[c]\n\t"
          "qsub16 %[c], %[zero], %[c]\n\t"
          "strd %[a], %[c], [%[q]]"
          : [a] "=&r"(a), [b] "=&r"(b), [c] "=&r"(c), [d] "=&r"(d)
          : [v] "r"(v), [q] "r"(q), [zero] "r"(0)
          : "s0", "s1", "s2", "s3", "memory");
#else
  for (std::size_t i = 0; i < 4; ++i) q[i] = to_q15(v[i]);
#endif
}

}  // namespace detail

template <class W>
class PolicyNet {
 public:
  static_assert(std::is_same_v<W, float> || std::is_same_v<W, std::int16_t>, "float or int16 weights");

  /// `net` must fit() (the caller checks once: the blob loader, or a static_assert on the header).
  explicit PolicyNet(const NetView<W>& net) : net_(net) {
    if constexpr (std::is_same_v<W, std::int16_t>) {
      // Which hidden layers the kernel can requantise (see Dot4Job), found once.
      for (std::size_t l = 0; l + 1 < net_.layers && l < kMaxPolicyLayers; ++l) {
        const LayerView<W>& v = net_.layer[l];
        bool right = v.shift != nullptr;
        for (std::size_t r = 0; right && r < v.rows; ++r) right = v.shift[r] > 0;
        right_shifts_ |= right ? 1U << l : 0U;
      }
    }
  }

  /// Starts an inference on `obs` (net.inputs() values in [−1, 1]).
  void begin(const float* obs) {
    const LayerView<W>& first = net_.layer[0];
    W* in = buf_[0].data();
    const std::size_t cols = first.cols, stride = first.stride;
    std::size_t i = 0;
    if constexpr (std::is_same_v<W, std::int16_t>) {
      for (; i + 4 <= cols; i += 4) detail::to_q15_x4(obs + i, in + i);
    }
    for (; i < cols; ++i) {
      if constexpr (std::is_same_v<W, float>) {
        in[i] = obs[i];
      } else {
        in[i] = to_q15(obs[i]);
      }
    }
    for (; i < stride; ++i) in[i] = W{};
    in_ = 0;
    layer_ = 0;
    row_ = 0;
    done_ = false;
  }

  /// Computes rows until at least `max_rows` are done (int16 blocks of kPolicyRowBlock may run
  /// past it by less than a block) or the outputs are ready; true once they are.
  bool run(std::size_t max_rows) {
    for (std::size_t n = 0; n < max_rows && !done_;) n += step(max_rows - n);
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
  /// Computes rows of the current layer until at least `budget` (≥ 1) are done or the layer is
  /// (int16: whole blocks of kPolicyRowBlock rows); returns how many.
  std::size_t step(std::size_t budget) {
    const LayerView<W>& v = net_.layer[layer_];
    const bool last = layer_ + 1 == net_.layers;
    const std::size_t rows = v.rows;
    const std::size_t stride = v.stride;
    const W* x = buf_[in_].data();
    W* y = buf_[in_ ^ 1U].data();
    const std::size_t first = row_;
    std::size_t row = first;
    if constexpr (std::is_same_v<W, float>) {
      for (; row < rows && row - first < budget; ++row) {
        const W* w = v.weights + row * stride;
        float acc = v.bias[row];
        for (std::size_t i = 0; i < v.cols; ++i) acc += w[i] * x[i];
        if (last) {
          out_[row] = tanh(acc);
        } else {
          y[row] = acc > 0.0f ? acc : 0.0f;
        }
      }
    } else {
      // A block of 4 rows a turn (the last one of the layer may have fewer: its padding rows are
      // computed and dropped); `row` is always a block's first. Hidden layers whose shifts are
      // all right shifts (the usual case) are requantised by the kernel itself.
      const std::int16_t* w = v.weights + row * stride;
      const bool in_kernel = !last && (right_shifts_ >> layer_ & 1U) != 0;
      detail::Dot4Job job;
      for (; row < rows && row - first < budget; row += kPolicyRowBlock, w += kPolicyRowBlock * stride) {
        const std::size_t n = rows - row < kPolicyRowBlock ? rows - row : kPolicyRowBlock;
        if (n == kPolicyRowBlock) {
          job.bias = v.bias + row;
        } else {  // the biases of a short block, zero for its padding rows, start from acc
          for (std::size_t k = 0; k < kPolicyRowBlock; ++k) job.acc[k] = k < n ? v.bias[row + k] : 0;
          job.bias = job.acc;
        }
        job.shift = in_kernel && n == kPolicyRowBlock ? v.shift + row : nullptr;
        job.y = y + row;
        detail::dot4_q15(w, x, stride, job);
        if (last) {
          for (std::size_t k = 0; k < n; ++k) out_[row + k] = tanh(static_cast<float>(job.acc[k]) * v.out_scale[row + k]);
        } else if (job.shift == nullptr) {
          for (std::size_t k = 0; k < n; ++k) y[row + k] = detail::requantise_relu(job.acc[k], v.shift[row + k]);
        }
      }
      if (row > rows) row = rows;
    }
    const std::size_t done = row - first;
    row_ = static_cast<std::uint16_t>(row);
    if (row < rows) return done;
    row_ = 0;
    if (last) {
      done_ = true;
      return done;
    }
    // The outputs become the next layer's inputs, its padding zero.
    ++layer_;
    for (std::size_t i = rows; i < net_.layer[layer_].stride; ++i) y[i] = W{};
    in_ ^= 1U;
    return done;
  }

  NetView<W> net_;
  /// The layers' inputs and outputs in turn: buf_[in_] the current layer's inputs.
  alignas(8) std::array<std::array<W, kMaxPolicyWidth>, 2> buf_{};
  std::array<float, kMaxPolicyActions> out_{};
  std::size_t layer_ = 0;
  unsigned in_ = 0;
  /// int16: bit l set if every shift of hidden layer l is a right shift (≥ 1).
  unsigned right_shifts_ = 0;
  std::uint16_t row_ = 0;
  bool done_ = false;
};

}  // namespace boogie::core
