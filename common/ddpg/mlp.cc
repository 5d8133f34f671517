#include "common/ddpg/mlp.h"

#include <cmath>

#include "glog/logging.h"

namespace mndq {
namespace {

void FillUniform(float bound, Rng& rng, float* data, int n) {
  for (int i = 0; i < n; ++i) data[i] = static_cast<float>((2 * rng.Uniform() - 1) * bound);
}

template <typename T>
std::vector<T> ZerosLike(const std::vector<T>& xs) {
  std::vector<T> zeros;
  for (const T& x : xs) zeros.push_back(T::Zero(x.rows(), x.cols()));
  return zeros;
}

}  // namespace

Mlp::Mlp(const std::vector<int>& sizes, Output output, float last_init, Rng& rng)
    : output_(output) {
  CHECK_GE(sizes.size(), 2u);
  for (size_t l = 0; l + 1 < sizes.size(); ++l) {
    const bool last = l + 2 == sizes.size();
    const float bound = last ? last_init : 1.0f / std::sqrt(static_cast<float>(sizes[l]));
    weights_.emplace_back(sizes[l + 1], sizes[l]);
    biases_.emplace_back(sizes[l + 1]);
    FillUniform(bound, rng, weights_.back().data(), static_cast<int>(weights_.back().size()));
    FillUniform(bound, rng, biases_.back().data(), static_cast<int>(biases_.back().size()));
  }
}

Eigen::MatrixXf Mlp::Forward(const Eigen::MatrixXf& x, Cache* cache) const {
  CHECK_EQ(x.rows(), inputs());
  if (cache != nullptr) {
    cache->outputs.clear();
    cache->outputs.push_back(x);
  }
  Eigen::MatrixXf a = x;
  for (int l = 0; l < layers(); ++l) {
    Eigen::MatrixXf z = (weights_[l] * a).colwise() + biases_[l];
    if (l + 1 < layers()) {
      a = z.cwiseMax(0.0f);
    } else {
      a = output_ == Output::kTanh ? Eigen::MatrixXf(z.array().tanh()) : z;
    }
    if (cache != nullptr) cache->outputs.push_back(a);
  }
  return a;
}

Eigen::MatrixXf Mlp::Backward(const Cache& cache, const Eigen::MatrixXf& d_output,
                              Gradients* gradients) const {
  CHECK_EQ(static_cast<int>(cache.outputs.size()), layers() + 1);
  gradients->weights.resize(layers());
  gradients->biases.resize(layers());
  // δ = dLoss/dz of the current layer.
  Eigen::MatrixXf delta = d_output;
  if (output_ == Output::kTanh) {
    delta.array() *= 1.0f - cache.outputs.back().array().square();
  }
  for (int l = layers() - 1; l >= 0; --l) {
    const Eigen::MatrixXf& input = cache.outputs[l];
    gradients->weights[l] = delta * input.transpose();
    gradients->biases[l] = delta.rowwise().sum();
    Eigen::MatrixXf d_input = weights_[l].transpose() * delta;
    if (l > 0) d_input.array() *= (input.array() > 0.0f).cast<float>();  // ReLU'
    delta = std::move(d_input);
  }
  return delta;
}

void Mlp::SoftUpdateFrom(const Mlp& source, float tau) {
  CHECK_EQ(layers(), source.layers());
  for (int l = 0; l < layers(); ++l) {
    weights_[l] = tau * source.weights_[l] + (1 - tau) * weights_[l];
    biases_[l] = tau * source.biases_[l] + (1 - tau) * biases_[l];
  }
}

Adam::Adam(const Mlp& net, float learning_rate, float beta1, float beta2, float epsilon)
    : lr_(learning_rate), beta1_(beta1), beta2_(beta2), epsilon_(epsilon) {
  m_.weights = ZerosLike(net.weights());
  m_.biases = ZerosLike(net.biases());
  v_ = m_;
}

void Adam::Step(const Mlp::Gradients& g, Mlp& net) {
  ++t_;
  const float c1 = 1 - std::pow(beta1_, static_cast<float>(t_));
  const float c2 = 1 - std::pow(beta2_, static_cast<float>(t_));
  auto update = [&](const auto& grad, auto& m, auto& v, auto& param) {
    m = beta1_ * m + (1 - beta1_) * grad;
    v = beta2_ * v + (1 - beta2_) * grad.cwiseProduct(grad);
    param.array() -= lr_ * (m.array() / c1) / ((v.array() / c2).sqrt() + epsilon_);
  };
  for (int l = 0; l < net.layers(); ++l) {
    update(g.weights[l], m_.weights[l], v_.weights[l], net.weights()[l]);
    update(g.biases[l], m_.biases[l], v_.biases[l], net.biases()[l]);
  }
}

}  // namespace mndq
