#include "common/run/ddpg_trainer.h"

#include "absl/strings/str_cat.h"
#include "common/agent/rewards.h"
#include "glog/logging.h"

namespace mndq {

Eigen::VectorXf DdpgFeatures(const GridWorld& env, int sensing_range) {
  const GridMap& map = env.map();
  const int k = map.NumTargets();
  Eigen::VectorXf f = Eigen::VectorXf::Zero(5 + k);
  const Cell robot = map.CellAt(env.robot());
  f[0] = map.width > 1 ? static_cast<float>(robot.x) / (map.width - 1) : 0;
  f[1] = map.height > 1 ? static_cast<float>(robot.y) / (map.height - 1) : 0;
  int dx = 0, dy = 0;
  if (map.HasPatrolman() && sensing_range > 0 && env.SensePatrol(&dx, &dy)) {
    f[2] = 1;
    f[3] = static_cast<float>(dx) / sensing_range;
    f[4] = static_cast<float>(dy) / sensing_range;
  }
  for (int t = 0; t < k; ++t) f[5 + t] = (env.collected() >> t) & 1u;
  return f;
}

std::unique_ptr<DdpgTrainer> DdpgTrainer::Create(std::unique_ptr<RunSetup> setup, uint64_t seed) {
  CHECK(setup->variant().neural);
  return std::unique_ptr<DdpgTrainer>(new DdpgTrainer(std::move(setup), seed));
}

DdpgTrainer::DdpgTrainer(std::unique_ptr<RunSetup> setup, uint64_t seed)
    : setup_(std::move(setup)),
      seed_(seed),
      env_(setup_->terrain(), setup_->params(), Rng(seed, 0, Stream::kEnvironment)),
      rng_(seed, 0, Stream::kPolicy),
      agent_(5 + setup_->map().NumTargets(), setup_->params().ddpg, setup_->params().gamma,
             Rng(seed, Rng::kLearnerOwner, Stream::kNetworkInit)),
      patrol_(setup_->layout().num_patrol_states * size_t{kNumPatrolBehaviours}, 0.0) {}

EpisodeSummary DdpgTrainer::Episode(GridWorld& env, Ddpg* learning, Rng* rng,
                                    std::vector<double>* patrol,
                                    RunSetup::StepRecord record) const {
  const Params& p = setup_->params();
  const int k = setup_->map().NumTargets();
  env.SetPatrolValues(patrol_);
  env.Reset();
  EpisodeSummary summary;
  Eigen::VectorXf s = DdpgFeatures(env, p.sensing_range);
  while (!env.Done()) {
    const Eigen::Vector2f a = learning ? learning->Explore(s, *rng) : agent_.Act(s);
    const int action = GridAction(a, p.stay_action);
    const StepEvents events = env.Step(action);
    const double reward = RewardsFor(events, p, k).task;
    Eigen::VectorXf next = DdpgFeatures(env, p.sensing_range);
    if (learning != nullptr) {
      learning->Remember(s, a, static_cast<float>(reward), next, events.success);
      learning->Step(*rng);
      LearnPatrol(*patrol, env.patrol_decision(), events.caught, events.Done(), p);
    }
    record(action, events);
    AddStep(events, reward, summary);
    s = std::move(next);
  }
  FinishSummary(env, summary);
  return summary;
}

EpisodeSummary DdpgTrainer::TrainEpisode() {
  const EpisodeSummary s = Episode(env_, &agent_, &rng_, &patrol_, [](int, const StepEvents&) {});
  env_steps_ += s.steps;
  return s;
}

EvalResult DdpgTrainer::Evaluate(int episodes, std::vector<TrajectoryStep>* trajectory) const {
  return setup_->EvaluateWith(seed_, episodes, trajectory,
                              [this](GridWorld& env, Rng&, RunSetup::StepRecord record) {
                                return Episode(env, nullptr, nullptr, nullptr, record);
                              });
}

std::string DdpgTrainer::UpdatesSummary() const {
  return absl::StrCat(agent_.updates(), " gradient steps");
}

}  // namespace mndq
