#include "common/env/grid_world.h"

#include <cmath>
#include <cstdlib>

#include "glog/logging.h"

namespace mndq {

std::shared_ptr<const Terrain> MakeTerrain(const GridMap& map, const Params& params) {
  const int radius =
      std::max(static_cast<int>(std::ceil(params.observation_radius)), params.sensing_range);
  return std::make_shared<const Terrain>(map, radius);
}

GridWorld::GridWorld(std::shared_ptr<const Terrain> terrain, const Params& params, Rng rng)
    : terrain_(std::move(terrain)),
      params_(params),
      rng_(rng),
      r_o_squared_(params.observation_radius * params.observation_radius),
      track_search_(terrain_->map(), 4 * static_cast<int>(std::ceil(params.observation_radius))),
      exit_cell_(terrain_->map().Index(terrain_->map().exit)),
      all_targets_((uint32_t{1} << terrain_->map().NumTargets()) - 1),
      patrol_states_(params.observation_radius),
      patrol_values_(static_cast<size_t>(patrol_states_.count()) * kNumPatrolBehaviours, 0.0) {
  CHECK_GE(terrain_->sight_radius(),
           std::min(params.sensing_range, std::max(map().width, map().height)));
  CHECK_GT(params.max_steps, 0) << "params not resolved";
  for (const Cell& t : map().targets) target_cells_.push_back(map().Index(t));
  Reset();
}

void GridWorld::Reset() {
  robot_ = map().Index(map().robot_start);
  const int n = map().NumPatrolmen();
  const int targets = static_cast<int>(target_cells_.size());
  patrols_.resize(n);
  patrol_targets_.resize(n);
  for (int i = 0; i < n; ++i) {
    patrols_[i] = map().Index(map().patrol_starts[i]);
    patrol_targets_[i] = targets == 0 ? 0 : i * targets / n;
  }
  patrol_decision_ = {};
  collected_ = 0;
  steps_ = 0;
  done_ = false;
}

void GridWorld::SetPatrolValues(const std::vector<double>& q) {
  CHECK_EQ(q.size(), patrol_values_.size()) << "Q_p of another r_o";
  patrol_values_ = q;
}

bool GridWorld::PatrolSeesRobot(int patrol, int robot) const {
  const int w = map().width;
  const int dx = robot % w - patrol % w;
  const int dy = robot / w - patrol / w;
  if (dx * dx + dy * dy > r_o_squared_) return false;
  return terrain_->LineOfSight(patrol, robot);
}

bool GridWorld::SensePatrol(int* dx, int* dy) const {
  const int w = map().width;
  int best = params_.sensing_range + 1;
  for (int p : patrols_) {
    const int ox = p % w - robot_ % w;
    const int oy = p / w - robot_ / w;
    const int d = std::abs(ox) + std::abs(oy);
    if (d >= best || !terrain_->LineOfSight(robot_, p)) continue;
    best = d;
    *dx = ox;
    *dy = oy;
  }
  return best <= params_.sensing_range;
}

PatrolDecision GridWorld::Decide(int patrol, int robot) {
  PatrolDecision d;
  const int w = map().width;
  d.state =
      static_cast<int32_t>(patrol_states_.Encode(robot % w - patrol % w, robot / w - patrol / w));
  bool track = false;
  if (params_.patrolman == PatrolMode::kScripted) {
    track = rng_.Bernoulli(params_.p_track);
  } else if (params_.patrol_epsilon > 0 && rng_.Uniform() < params_.patrol_epsilon) {
    track = rng_.Bernoulli(0.5);
  } else {
    const double* q = &patrol_values_[static_cast<size_t>(d.state) * kNumPatrolBehaviours];
    track = q[kTrack] > q[kPatrol] || (q[kTrack] == q[kPatrol] && rng_.Bernoulli(0.5));
  }
  d.behaviour = track ? kTrack : kPatrol;
  return d;
}

StepEvents GridWorld::Step(int action) {
  DCHECK(!done_);
  DCHECK(action >= 0 && action < params_.NumActions());
  StepEvents e;
  ++steps_;
  const GridMap& m = map();
  const int old_robot = robot_;
  const Cell at = m.CellAt(robot_);
  const Cell to{at.x + kActionDx[action], at.y + kActionDy[action]};
  if (m.IsFree(to)) {
    robot_ = m.Index(to);
  } else {
    e.bump = true;
  }

  patrol_decision_ = {};
  int reported = -1;  // the patrolman whose decision patrol_decision_ holds
  int reported_distance = 0;
  const int w = m.width;
  for (int i = 0; i < static_cast<int>(patrols_.size()); ++i) {
    int& patrol = patrols_[i];
    const int old_patrol = patrol;
    // Both move at once: the patrolman acts on where the robot was.
    PatrolDecision d;
    if (PatrolSeesRobot(patrol, old_robot)) d = Decide(patrol, old_robot);
    if (d.behaviour == kTrack) {
      patrol = track_search_.StepToward(patrol, old_robot);
    } else if (!target_cells_.empty()) {
      int& target = patrol_targets_[i];
      if (patrol == target_cells_[target]) {
        target = (target + 1) % static_cast<int>(target_cells_.size());
      }
      patrol = terrain_->StepTowardTarget(patrol, target);
    }
    if (robot_ == patrol || (robot_ == old_patrol && patrol == old_robot)) e.caught = true;
    if (d.state == 0) continue;
    const int distance =
        std::abs(old_robot % w - old_patrol % w) + std::abs(old_robot / w - old_patrol / w);
    if (reported >= 0 && distance >= reported_distance) continue;
    if (PatrolSeesRobot(patrol, robot_)) {
      d.next_state = static_cast<int32_t>(
          patrol_states_.Encode(robot_ % w - patrol % w, robot_ / w - patrol / w));
    }
    patrol_decision_ = d;
    reported = i;
    reported_distance = distance;
  }

  if (robot_ != old_robot) {
    for (int t = 0; t < static_cast<int>(target_cells_.size()); ++t) {
      if (robot_ != target_cells_[t]) continue;
      e.entered_target = static_cast<int8_t>(t);
      e.collected = !(collected_ >> t & 1u);
      collected_ |= uint32_t{1} << t;
    }
    if (robot_ == exit_cell_) {
      e.entered_exit = true;
      e.success = collected_ == all_targets_;
    }
  }
  if (!e.success && steps_ >= params_.max_steps) e.timeout = true;
  done_ = e.success || e.timeout;
  return e;
}

}  // namespace mndq
