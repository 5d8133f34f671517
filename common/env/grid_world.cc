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
      track_search_(terrain_->map(), 4 * static_cast<int>(std::ceil(params.observation_radius)),
                    &terrain_->obstacle_sums()),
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
  robot_xy_ = map().robot_start;
  const int n = map().NumPatrolmen();
  const int targets = static_cast<int>(target_cells_.size());
  patrols_.resize(n);
  patrol_xy_.resize(n);
  patrol_targets_.resize(n);
  for (int i = 0; i < n; ++i) {
    patrols_[i] = map().Index(map().patrol_starts[i]);
    patrol_xy_[i] = map().patrol_starts[i];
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

bool GridWorld::PatrolSeesRobot(int patrol, int robot, int dx, int dy) const {
  if (dx * dx + dy * dy > r_o_squared_) return false;
  return terrain_->LineOfSight(patrol, robot, dx, dy);
}

bool GridWorld::SensePatrol(int* dx, int* dy) const {
  int best = params_.sensing_range + 1;
  for (size_t i = 0; i < patrols_.size(); ++i) {
    const int ox = patrol_xy_[i].x - robot_xy_.x;
    const int oy = patrol_xy_[i].y - robot_xy_.y;
    const int d = std::abs(ox) + std::abs(oy);
    if (d >= best || !terrain_->LineOfSight(robot_, patrols_[i], ox, oy)) continue;
    best = d;
    *dx = ox;
    *dy = oy;
  }
  return best <= params_.sensing_range;
}

PatrolDecision GridWorld::Decide(int dx, int dy) {
  PatrolDecision d;
  d.state = static_cast<int32_t>(patrol_states_.Encode(dx, dy));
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

namespace {

// The coordinates of `to`, one step (or none) from `from` at `at`: no division. A vertical
// step is told first, so a map one cell wide (where ±1 is also ±width) is right too.
Cell Moved(Cell at, int from, int to, int width) {
  const int d = to - from;
  if (d == width) return {at.x, at.y + 1};
  if (d == -width) return {at.x, at.y - 1};
  return {at.x + d, at.y};
}

}  // namespace

StepEvents GridWorld::Step(int action) {
  DCHECK(!done_);
  DCHECK(action >= 0 && action < params_.NumActions());
  StepEvents e;
  ++steps_;
  const GridMap& m = map();
  const int old_robot = robot_;
  const Cell at = robot_xy_;
  const Cell to{at.x + kActionDx[action], at.y + kActionDy[action]};
  if (m.IsFree(to)) {
    robot_ = m.Index(to);
    robot_xy_ = to;
  } else {
    e.bump = true;
  }

  patrol_decision_ = {};
  int reported = -1;  // the patrolman whose decision patrol_decision_ holds
  int reported_distance = 0;
  for (int i = 0; i < static_cast<int>(patrols_.size()); ++i) {
    int& patrol = patrols_[i];
    Cell& patrol_xy = patrol_xy_[i];
    const int old_patrol = patrol;
    const Cell old_xy = patrol_xy;
    // Both move at once: the patrolman acts on where the robot was.
    const int seen_dx = at.x - old_xy.x, seen_dy = at.y - old_xy.y;
    PatrolDecision d;
    if (PatrolSeesRobot(old_patrol, old_robot, seen_dx, seen_dy)) d = Decide(seen_dx, seen_dy);
    if (d.behaviour == kTrack) {
      patrol = track_search_.StepToward(patrol, old_robot);
    } else if (!target_cells_.empty()) {
      int& target = patrol_targets_[i];
      if (patrol == target_cells_[target]) {
        target = (target + 1) % static_cast<int>(target_cells_.size());
      }
      patrol = terrain_->StepTowardTarget(patrol, target);
    }
    patrol_xy = Moved(old_xy, old_patrol, patrol, m.width);
    if (robot_ == patrol || (robot_ == old_patrol && patrol == old_robot)) e.caught = true;
    if (d.state == 0) continue;
    const int distance = std::abs(seen_dx) + std::abs(seen_dy);
    if (reported >= 0 && distance >= reported_distance) continue;
    const int next_dx = robot_xy_.x - patrol_xy.x, next_dy = robot_xy_.y - patrol_xy.y;
    if (PatrolSeesRobot(patrol, robot_, next_dx, next_dy)) {
      d.next_state = static_cast<int32_t>(patrol_states_.Encode(next_dx, next_dy));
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
