#include "common/run/proto_convert.h"

namespace mndq {

proto::Params ToProto(const Params& p) {
  proto::Params q;
  proto::DdpgParams* d = q.mutable_ddpg();
#define MNDQ_TASK_TO_PROTO(type, name, ...) q.set_##name(p.name);
#define MNDQ_DDPG_TO_PROTO(type, name, ...) d->set_##name(p.ddpg.name);
  MNDQ_TASK_PARAMS(MNDQ_TASK_TO_PROTO)
  MNDQ_DDPG_PARAMS(MNDQ_DDPG_TO_PROTO)
#undef MNDQ_TASK_TO_PROTO
#undef MNDQ_DDPG_TO_PROTO
  q.set_patrolman(PatrolModeName(p.patrolman));
  return q;
}

Params FromProto(const proto::Params& q) {
  Params p;
#define MNDQ_TASK_FROM_PROTO(type, name, ...) p.name = q.name();
#define MNDQ_DDPG_FROM_PROTO(type, name, ...) p.ddpg.name = q.ddpg().name();
  MNDQ_TASK_PARAMS(MNDQ_TASK_FROM_PROTO)
  if (q.has_ddpg()) {  // configurations written before DDPG existed keep the defaults
    MNDQ_DDPG_PARAMS(MNDQ_DDPG_FROM_PROTO)
  }
#undef MNDQ_TASK_FROM_PROTO
#undef MNDQ_DDPG_FROM_PROTO
  // Configurations written before the patrolman learned ran the scripted one; a word this build
  // does not know is refused by RunSetup::FromConfig.
  p.patrolman = q.patrolman() == "learned" ? PatrolMode::kLearned : PatrolMode::kScripted;
  return p;
}

void ToProto(const EpisodeSummary& s, proto::EpisodeRecord* r) {
  r->set_reward(s.reward);
  r->set_steps(s.steps);
  r->set_collisions(s.collisions);
  r->set_targets(s.targets);
  r->set_success(s.success);
}

EpisodeSummary FromProto(const proto::EpisodeRecord& r) {
  EpisodeSummary s;
  s.reward = r.reward();
  s.steps = r.steps();
  s.collisions = r.collisions();
  s.targets = r.targets();
  s.success = r.success();
  return s;
}

proto::EvalSummary ToProto(const EvalResult& eval) {
  proto::EvalSummary e;
  e.set_episodes(eval.episodes);
  e.set_success_rate(eval.success_rate);
  e.set_mean_collisions(eval.mean_collisions);
  e.set_mean_steps(eval.mean_steps);
  e.set_mean_reward(eval.mean_reward);
  e.set_games(eval.game.games);
  e.set_games_mixed(eval.game.mixed);
  e.set_games_same_action(eval.game.same_action);
  e.set_games_avoid(eval.game.avoid);
  return e;
}

}  // namespace mndq
