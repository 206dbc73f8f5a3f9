#include "boogie/train/mlp.hpp"

#include <cmath>
#include <stdexcept>

namespace boogie::train {

Mlp::Mlp(const std::vector<int>& sizes, Output output, std::mt19937_64& rng, double final_init) : sizes_(sizes), output_(output) {
  if (sizes.size() < 2) throw std::invalid_argument("mlp: needs an input and an output size");
  for (std::size_t k = 0; k + 1 < sizes.size(); ++k) {
    const bool last = k + 2 == sizes.size();
    const double bound = last ? final_init : 1.0 / std::sqrt(static_cast<double>(sizes[k]));
    std::uniform_real_distribution<double> u(-bound, bound);
    Matrix w(sizes[k + 1], sizes[k]);
    Vector b(sizes[k + 1]);
    for (Eigen::Index i = 0; i < w.size(); ++i) w.data()[i] = u(rng);
    for (Eigen::Index i = 0; i < b.size(); ++i) b[i] = u(rng);
    w_.push_back(w);
    b_.push_back(b);
    gw_.push_back(Matrix::Zero(w.rows(), w.cols()));
    gb_.push_back(Vector::Zero(b.size()));
  }
}

const Matrix& Mlp::forward(const Matrix& x) {
  a_.resize(w_.size() + 1);
  a_[0] = x;
  for (std::size_t k = 0; k < w_.size(); ++k) {
    Matrix z = w_[k] * a_[k];
    z.colwise() += b_[k];
    const bool last = k + 1 == w_.size();
    if (!last) a_[k + 1] = z.cwiseMax(0.0);
    else a_[k + 1] = output_ == Output::kTanh ? Matrix(z.array().tanh()) : z;
  }
  return a_.back();
}

Matrix Mlp::predict(const Matrix& x) const {
  Matrix h = x;
  for (std::size_t k = 0; k < w_.size(); ++k) {
    Matrix z = w_[k] * h;
    z.colwise() += b_[k];
    const bool last = k + 1 == w_.size();
    if (!last) h = z.cwiseMax(0.0);
    else h = output_ == Output::kTanh ? Matrix(z.array().tanh()) : z;
  }
  return h;
}

std::vector<double> Mlp::predict(const std::vector<double>& x) const {
  const Matrix y = predict(Eigen::Map<const Matrix>(x.data(), static_cast<Eigen::Index>(x.size()), 1));
  return std::vector<double>(y.data(), y.data() + y.size());
}

Matrix Mlp::backward(const Matrix& dy, bool accumulate) {
  if (a_.size() != w_.size() + 1) throw std::logic_error("mlp: backward without forward");
  Matrix dz = dy;
  if (output_ == Output::kTanh) dz = (dy.array() * (1.0 - a_.back().array().square())).matrix();
  for (std::size_t k = w_.size(); k-- > 0;) {
    if (accumulate) {
      gw_[k].noalias() += dz * a_[k].transpose();
      gb_[k] += dz.rowwise().sum();
    }
    Matrix da = w_[k].transpose() * dz;
    if (k > 0) dz = (da.array() * (a_[k].array() > 0.0).cast<double>()).matrix();  // ReLU
    else return da;
  }
  return dz;
}

void Mlp::zero_grad() {
  for (auto& g : gw_) g.setZero();
  for (auto& g : gb_) g.setZero();
}

void Mlp::soft_update(const Mlp& src, double kappa) {
  for (std::size_t k = 0; k < w_.size(); ++k) {
    w_[k] = kappa * src.w_[k] + (1.0 - kappa) * w_[k];
    b_[k] = kappa * src.b_[k] + (1.0 - kappa) * b_[k];
  }
}

std::size_t Mlp::parameter_count() const {
  std::size_t n = 0;
  for (std::size_t k = 0; k < w_.size(); ++k) n += static_cast<std::size_t>(w_[k].size() + b_[k].size());
  return n;
}

Adam::Adam(const Mlp& net, double learning_rate, double beta1, double beta2, double epsilon)
    : lr_(learning_rate), beta1_(beta1), beta2_(beta2), eps_(epsilon) {
  for (const Matrix& w : net.weights()) {
    m_.push_back(Matrix::Zero(w.rows(), w.cols()));
    v_.push_back(Matrix::Zero(w.rows(), w.cols()));
  }
  for (const Vector& b : net.biases()) {
    m_.push_back(Matrix::Zero(b.size(), 1));
    v_.push_back(Matrix::Zero(b.size(), 1));
  }
}

void Adam::step(Mlp& net) {
  ++t_;
  const double c1 = 1.0 - std::pow(beta1_, static_cast<double>(t_));
  const double c2 = 1.0 - std::pow(beta2_, static_cast<double>(t_));
  const std::size_t layers = net.layers();
  const auto update = [&](Eigen::Ref<Matrix> p, const Eigen::Ref<const Matrix>& g, Matrix& m, Matrix& v) {
    m = beta1_ * m + (1.0 - beta1_) * g;
    v = beta2_ * v + (1.0 - beta2_) * g.cwiseProduct(g);
    p.array() -= lr_ * (m.array() / c1) / ((v.array() / c2).sqrt() + eps_);
  };
  for (std::size_t k = 0; k < layers; ++k) {
    update(net.weights()[k], net.weight_grads()[k], m_[k], v_[k]);
    update(net.biases()[k], net.bias_grads()[k], m_[layers + k], v_[layers + k]);
  }
  net.zero_grad();
}

}  // namespace boogie::train
