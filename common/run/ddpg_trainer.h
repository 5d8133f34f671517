// The DDPG baseline on the grid world (DESIGN.md §7): the agent of common/ddpg/ddpg.h acting
// through GridAction, on these features of the robot's observation (all in [-1, 1]):
//   x / (W − 1), y / (H − 1)              the robot's normalised position
//   seen, Δx / d_max, Δy / d_max          the patrolman's offset when sensed, else 0 0 0
//   one bit per target                    collected
// It learns the task reward (what the flat tabular variants learn). Reaching the exit with
// every target is terminal; a time-out is not (it bootstraps).
#ifndef MNDQ_COMMON_RUN_DDPG_TRAINER_H_
#define MNDQ_COMMON_RUN_DDPG_TRAINER_H_

#include <memory>

#include "Eigen/Dense"
#include "common/ddpg/ddpg.h"
#include "common/env/grid_world.h"
#include "common/run/trainer.h"

namespace mndq {

// The features above, for the world's current state.
Eigen::VectorXf DdpgFeatures(const GridWorld& env, int sensing_range);

class DdpgTrainer : public Trainer {
 public:
  // `setup` of the "ddpg" algorithm.
  static std::unique_ptr<DdpgTrainer> Create(std::unique_ptr<RunSetup> setup, uint64_t seed);

  EpisodeSummary TrainEpisode() override;
  EvalResult Evaluate(int episodes, std::vector<TrajectoryStep>* trajectory) const override;
  uint64_t env_steps() const override { return env_steps_; }
  std::string UpdatesSummary() const override;
  const AgentTables* tables() const override { return nullptr; }
  const RunSetup& setup() const override { return *setup_; }
  const Ddpg& agent() const { return agent_; }

 private:
  DdpgTrainer(std::unique_ptr<RunSetup> setup, uint64_t seed);
  // One episode in `env`: greedy with `agent_` when `learning` is null, else exploring with
  // `learning` (the agent itself) and `rng`, and learning from every step (the patrolman's
  // Q_p too, in `patrol`, non-null exactly when `learning` is).
  EpisodeSummary Episode(GridWorld& env, Ddpg* learning, Rng* rng, std::vector<double>* patrol,
                         RunSetup::StepRecord record) const;

  std::unique_ptr<RunSetup> setup_;
  uint64_t seed_;
  GridWorld env_;
  Rng rng_;  // exploration noise and minibatches
  Ddpg agent_;
  // The learned patrolman's Q_p: DDPG has no AgentTables, so the trainer keeps it (the same
  // LearnPatrol as the tabular learner's).
  std::vector<double> patrol_;
  uint64_t env_steps_ = 0;
};

}  // namespace mndq

#endif  // MNDQ_COMMON_RUN_DDPG_TRAINER_H_
