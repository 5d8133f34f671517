// The DDPG agent (Lillicrap et al. 2016) of the paper's baseline (DESIGN.md §7), independent
// of the grid world: a feature vector in, a 2-D action in [-1, 1]² out. An actor μ(s) and a
// critic Q(s, a), both MLPs (common/ddpg/mlp.h), their target copies μ', Q' with soft updates,
// a replay buffer, and Gaussian exploration noise.
//
// One gradient step on a minibatch of B transitions (s, a, r, s', terminal):
//   y = r + γ·(1 − terminal)·Q'(s', μ'(s'))
//   critic: minimise (1/B) Σ (Q(s, a) − y)²
//   actor: maximise (1/B) Σ Q(s, μ(s)) (the gradient flows through the critic's input a)
//   θ' ← τθ + (1 − τ)θ' for both target networks
#ifndef MNDQ_COMMON_DDPG_DDPG_H_
#define MNDQ_COMMON_DDPG_DDPG_H_

#include <cstdint>

#include "Eigen/Dense"
#include "common/ddpg/mlp.h"
#include "common/env/params.h"
#include "common/util/random.h"

namespace mndq {

class Ddpg {
 public:
  static constexpr int kActionDims = 2;

  // `params` validated (ValidateDdpgParams). The networks start from `init_rng`.
  Ddpg(int features, const DdpgParams& params, double gamma, Rng init_rng);

  int features() const { return features_; }
  // μ(s): the greedy action.
  Eigen::Vector2f Act(const Eigen::VectorXf& state) const;
  // Uniformly random during the warm-up, then μ(s) plus Gaussian noise, clipped to [-1, 1]².
  Eigen::Vector2f Explore(const Eigen::VectorXf& state, Rng& rng) const;
  // Into the replay buffer (the oldest transition goes when it is full). `terminal`: the
  // episode ended in a way that is part of the task (a time-out is not: it bootstraps).
  void Remember(const Eigen::VectorXf& state, const Eigen::Vector2f& action, float reward,
                const Eigen::VectorXf& next_state, bool terminal);
  // Counts a step; every `train_every` steps after the warm-up, one gradient step on a
  // minibatch drawn uniformly from the buffer.
  void Step(Rng& rng);
  // One gradient step now (the buffer must hold a minibatch).
  void Learn(Rng& rng);

  double Q(const Eigen::VectorXf& state, const Eigen::Vector2f& action) const;
  int64_t steps() const { return steps_; }
  int64_t updates() const { return updates_; }
  int64_t stored() const { return stored_; }

 private:
  Eigen::MatrixXf CriticInput(const Eigen::MatrixXf& states, const Eigen::MatrixXf& actions) const;

  int features_;
  DdpgParams params_;
  float gamma_;
  Mlp actor_, critic_, target_actor_, target_critic_;
  Adam actor_adam_, critic_adam_;
  // The replay buffer, one transition per column.
  Eigen::MatrixXf states_, actions_, next_states_;
  Eigen::VectorXf rewards_, terminals_;
  int64_t stored_ = 0;  // transitions ever stored
  int64_t steps_ = 0;
  int64_t updates_ = 0;
};

// A 2-D action to a grid action: O when its norm is below 0.5 (and O is allowed), else the
// nearest of N S E W (y grows down the map: N is a_y < 0).
int GridAction(const Eigen::Vector2f& action, bool stay_action);

}  // namespace mndq

#endif  // MNDQ_COMMON_DDPG_DDPG_H_
