#include "common/ddpg/ddpg.h"

#include <cmath>

#include "common/env/events.h"
#include "glog/logging.h"

namespace mndq {
namespace {

float Gaussian(Rng& rng) {                // Box–Muller
  const double u1 = 1.0 - rng.Uniform();  // (0, 1]
  const double u2 = rng.Uniform();
  return static_cast<float>(std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2));
}

std::vector<int> Sizes(int in, int hidden, int out) { return {in, hidden, hidden, out}; }

}  // namespace

Ddpg::Ddpg(int features, const DdpgParams& params, double gamma, Rng init_rng)
    : features_(features),
      params_(params),
      gamma_(static_cast<float>(gamma)),
      actor_(Sizes(features, params.hidden, kActionDims), Mlp::Output::kTanh, 3e-3f, init_rng),
      critic_(Sizes(features + kActionDims, params.hidden, 1), Mlp::Output::kLinear, 3e-3f,
              init_rng),
      target_actor_(actor_),
      target_critic_(critic_),
      actor_adam_(actor_, static_cast<float>(params.actor_lr)),
      critic_adam_(critic_, static_cast<float>(params.critic_lr)),
      states_(features, params.buffer),
      actions_(kActionDims, params.buffer),
      next_states_(features, params.buffer),
      rewards_(params.buffer),
      terminals_(params.buffer) {}

Eigen::Vector2f Ddpg::Act(const Eigen::VectorXf& state) const {
  return actor_.Forward(state, nullptr).col(0);
}

Eigen::Vector2f Ddpg::Explore(const Eigen::VectorXf& state, Rng& rng) const {
  Eigen::Vector2f a;
  if (steps_ < params_.warmup) {
    for (int i = 0; i < kActionDims; ++i) a[i] = static_cast<float>(2 * rng.Uniform() - 1);
    return a;
  }
  a = Act(state);
  for (int i = 0; i < kActionDims; ++i) {
    a[i] = std::clamp(a[i] + static_cast<float>(params_.noise) * Gaussian(rng), -1.0f, 1.0f);
  }
  return a;
}

void Ddpg::Remember(const Eigen::VectorXf& state, const Eigen::Vector2f& action, float reward,
                    const Eigen::VectorXf& next_state, bool terminal) {
  const int64_t i = stored_ % params_.buffer;
  states_.col(i) = state;
  actions_.col(i) = action;
  next_states_.col(i) = next_state;
  rewards_[i] = reward * static_cast<float>(params_.reward_scale);
  terminals_[i] = terminal ? 1.0f : 0.0f;
  ++stored_;
}

void Ddpg::Step(Rng& rng) {
  ++steps_;
  if (steps_ <= params_.warmup || stored_ < params_.batch) return;
  if (steps_ % params_.train_every == 0) Learn(rng);
}

Eigen::MatrixXf Ddpg::CriticInput(const Eigen::MatrixXf& states,
                                  const Eigen::MatrixXf& actions) const {
  Eigen::MatrixXf x(features_ + kActionDims, states.cols());
  x.topRows(features_) = states;
  x.bottomRows(kActionDims) = actions;
  return x;
}

void Ddpg::Learn(Rng& rng) {
  const int b = params_.batch;
  const int64_t size = std::min<int64_t>(stored_, params_.buffer);
  CHECK_GE(size, b);
  Eigen::MatrixXf s(features_, b), a(kActionDims, b), s2(features_, b);
  Eigen::RowVectorXf r(b), not_terminal(b);
  for (int j = 0; j < b; ++j) {
    const int64_t i = rng.UniformInt(static_cast<uint32_t>(size));
    s.col(j) = states_.col(i);
    a.col(j) = actions_.col(i);
    s2.col(j) = next_states_.col(i);
    r[j] = rewards_[i];
    not_terminal[j] = 1.0f - terminals_[i];
  }
  // Critic.
  const Eigen::MatrixXf next_q =
      target_critic_.Forward(CriticInput(s2, target_actor_.Forward(s2, nullptr)), nullptr);
  const Eigen::RowVectorXf y = r + gamma_ * not_terminal.cwiseProduct(next_q.row(0));
  Mlp::Cache critic_cache;
  const Eigen::MatrixXf q = critic_.Forward(CriticInput(s, a), &critic_cache);
  Mlp::Gradients critic_grads;
  critic_.Backward(critic_cache, (2.0f / b) * (q.row(0) - y), &critic_grads);
  critic_adam_.Step(critic_grads, critic_);
  // Actor: dLoss/da = −(1/B)·dQ/da, through the (updated) critic's input.
  Mlp::Cache actor_cache;
  const Eigen::MatrixXf mu = actor_.Forward(s, &actor_cache);
  Mlp::Cache q_cache;
  critic_.Forward(CriticInput(s, mu), &q_cache);
  Mlp::Gradients unused;
  const Eigen::MatrixXf d_input =
      critic_.Backward(q_cache, Eigen::MatrixXf::Constant(1, b, -1.0f / b), &unused);
  Mlp::Gradients actor_grads;
  actor_.Backward(actor_cache, d_input.bottomRows(kActionDims), &actor_grads);
  actor_adam_.Step(actor_grads, actor_);
  // Targets.
  const float tau = static_cast<float>(params_.tau);
  target_actor_.SoftUpdateFrom(actor_, tau);
  target_critic_.SoftUpdateFrom(critic_, tau);
  ++updates_;
}

double Ddpg::Q(const Eigen::VectorXf& state, const Eigen::Vector2f& action) const {
  return critic_.Forward(CriticInput(state, action), nullptr)(0, 0);
}

int GridAction(const Eigen::Vector2f& a, bool stay_action) {
  if (stay_action && a.norm() < 0.5f) return kStay;
  if (std::abs(a.x()) > std::abs(a.y())) return a.x() > 0 ? kEast : kWest;
  return a.y() < 0 ? kNorth : kSouth;
}

}  // namespace mndq
