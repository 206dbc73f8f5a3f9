// A fully connected network for the actor and the critic (thesis 4.3, figs. 4.1-4.2): layers of
// `sizes`, ReLU between them, an optional tanh on the output. Batches are matrices whose
// columns are samples. Double precision: the gradients are checked against finite differences,
// and training is reproducible to the bit for a seed. Written by hand rather than with a deep-
// learning library: Debian 12 packages none for C++ that would fit (docs/ARCHITECTURE.md).
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace boogie::train {

using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;

enum class Output : std::uint8_t { kLinear, kTanh };

class Mlp {
 public:
  Mlp() = default;
  /// Hidden layers: weights and biases U(±1/√fan_in); the last layer U(±final_init) so that the
  /// first outputs are near zero (Lillicrap et al., as the thesis' DDPG).
  Mlp(const std::vector<int>& sizes, Output output, std::mt19937_64& rng, double final_init = 3e-3);

  /// y = f(x) for a batch; keeps what backward() needs.
  const Matrix& forward(const Matrix& x);
  /// y = f(x) without keeping anything (inference, targets).
  Matrix predict(const Matrix& x) const;
  /// The same for one sample.
  std::vector<double> predict(const std::vector<double>& x) const;
  /// Given dL/dy for the last forward(), adds dL/dθ to the gradients (if `accumulate`) and
  /// returns dL/dx.
  Matrix backward(const Matrix& dy, bool accumulate = true);
  void zero_grad();

  /// θ ← κ·θ_src + (1 − κ)·θ (the soft target update).
  void soft_update(const Mlp& src, double kappa);

  const std::vector<int>& sizes() const { return sizes_; }
  Output output() const { return output_; }
  std::size_t layers() const { return w_.size(); }
  std::vector<Matrix>& weights() { return w_; }
  std::vector<Vector>& biases() { return b_; }
  const std::vector<Matrix>& weights() const { return w_; }
  const std::vector<Vector>& biases() const { return b_; }
  const std::vector<Matrix>& weight_grads() const { return gw_; }
  const std::vector<Vector>& bias_grads() const { return gb_; }
  std::size_t parameter_count() const;

 private:
  std::vector<int> sizes_;
  Output output_ = Output::kLinear;
  std::vector<Matrix> w_, gw_;
  std::vector<Vector> b_, gb_;
  std::vector<Matrix> a_;  // a_[0] = x, a_[k] = layer k's output (after its activation)
};

/// Adam (Kingma and Ba), one per network.
class Adam {
 public:
  Adam() = default;
  Adam(const Mlp& net, double learning_rate, double beta1 = 0.9, double beta2 = 0.999, double epsilon = 1e-8);
  /// θ ← θ − lr·m̂/(√v̂ + ε) with the network's gradients; then zeroes them.
  void step(Mlp& net);
  std::uint64_t steps() const { return t_; }
  std::vector<Matrix>& moments() { return m_; }   ///< first moments, weights then biases (serialisation)
  std::vector<Matrix>& variances() { return v_; }
  std::uint64_t& step_count() { return t_; }

 private:
  double lr_ = 1e-3, beta1_ = 0.9, beta2_ = 0.999, eps_ = 1e-8;
  std::uint64_t t_ = 0;
  std::vector<Matrix> m_, v_;  // per layer: weights, then biases as one-column matrices
};

}  // namespace boogie::train
