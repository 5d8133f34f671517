// A small fully connected network for the DDPG baseline (DESIGN.md §7), on Eigen: ReLU hidden
// layers and a linear or tanh output. A batch is a matrix with one sample per column.
// Backward gives the gradient of a loss with respect to every weight and to the input: the
// actor's update needs dQ/da through the critic.
#ifndef MNDQ_COMMON_DDPG_MLP_H_
#define MNDQ_COMMON_DDPG_MLP_H_

#include <vector>

#include "Eigen/Dense"
#include "common/util/random.h"

namespace mndq {

class Mlp {
 public:
  enum class Output { kLinear, kTanh };

  // The outputs of every layer of one forward pass (outputs[0] is the input), kept for Backward.
  struct Cache {
    std::vector<Eigen::MatrixXf> outputs;
  };
  struct Gradients {
    std::vector<Eigen::MatrixXf> weights;
    std::vector<Eigen::VectorXf> biases;
  };

  // `sizes`: input, hidden…, output (at least two). Weights of a layer with fan-in n start
  // uniform in ±1/√n, the last layer's in ±`last_init` (Lillicrap et al. 2016, §7).
  Mlp(const std::vector<int>& sizes, Output output, float last_init, Rng& rng);

  int inputs() const { return static_cast<int>(weights_.front().cols()); }
  int outputs() const { return static_cast<int>(weights_.back().rows()); }
  int layers() const { return static_cast<int>(weights_.size()); }

  // `x`: inputs × batch. `cache` may be null when no Backward follows.
  Eigen::MatrixXf Forward(const Eigen::MatrixXf& x, Cache* cache) const;
  // `d_output`: dLoss/dOutput (outputs × batch) of the pass that filled `cache`. Fills
  // `gradients` (summed over the batch) and returns dLoss/dInput (inputs × batch).
  Eigen::MatrixXf Backward(const Cache& cache, const Eigen::MatrixXf& d_output,
                           Gradients* gradients) const;

  // θ ← τ·θ_source + (1 − τ)·θ: the target networks' soft update. Same shapes required.
  void SoftUpdateFrom(const Mlp& source, float tau);

  std::vector<Eigen::MatrixXf>& weights() { return weights_; }
  std::vector<Eigen::VectorXf>& biases() { return biases_; }
  const std::vector<Eigen::MatrixXf>& weights() const { return weights_; }
  const std::vector<Eigen::VectorXf>& biases() const { return biases_; }

 private:
  Output output_;
  std::vector<Eigen::MatrixXf> weights_;  // layer l: sizes[l+1] × sizes[l]
  std::vector<Eigen::VectorXf> biases_;
};

// Adam (Kingma & Ba 2015) over one network's parameters.
class Adam {
 public:
  Adam(const Mlp& net, float learning_rate, float beta1 = 0.9f, float beta2 = 0.999f,
       float epsilon = 1e-8f);
  void Step(const Mlp::Gradients& gradients, Mlp& net);

 private:
  float lr_, beta1_, beta2_, epsilon_;
  int t_ = 0;
  Mlp::Gradients m_, v_;
};

}  // namespace mndq

#endif  // MNDQ_COMMON_DDPG_MLP_H_
