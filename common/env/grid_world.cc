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
  patrol_ = map().Index(map().patrol_start);
  patrol_target_ = 0;
  patrol_decision_ = {};
  collected_ = 0;
  steps_ = 0;
  done_ = false;
}

void GridWorld::SetPatrolValues(const std::vector<double>& q) {
  CHECK_EQ(q.size(), patrol_values_.size()) << "Q_p of another r_o";
  patrol_values_ = q;
}

bool GridWorld::PatrolSeesRobot(int robot) const {
  const int w = map().width;
  const int dx = robot % w - patrol_ % w;
  const int dy = robot / w - patrol_ / w;
  if (dx * dx + dy * dy > r_o_squared_) return false;
  return terrain_->LineOfSight(patrol_, robot);
}

bool GridWorld::SensePatrol(int* dx, int* dy) const {
  if (!map().has_patrolman) return false;
  const int w = map().width;
  const int ox = patrol_ % w - robot_ % w;
  const int oy = patrol_ / w - robot_ / w;
  if (std::abs(ox) + std::abs(oy) > params_.sensing_range) return false;
  if (!terrain_->LineOfSight(robot_, patrol_)) return false;
  *dx = ox;
  *dy = oy;
  return true;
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

  if (m.has_patrolman) {
    const int old_patrol = patrol_;
    patrol_decision_ = {};
    // Both move at once: the patrolman acts on where the robot was.
    bool track = false;
    if (PatrolSeesRobot(old_robot)) {
      const int w = m.width;
      patrol_decision_.state = static_cast<int32_t>(
          patrol_states_.Encode(old_robot % w - patrol_ % w, old_robot / w - patrol_ / w));
      if (params_.patrolman == PatrolMode::kScripted) {
        track = rng_.Bernoulli(params_.p_track);
      } else if (params_.patrol_epsilon > 0 && rng_.Uniform() < params_.patrol_epsilon) {
        track = rng_.Bernoulli(0.5);
      } else {
        const double* q =
            &patrol_values_[static_cast<size_t>(patrol_decision_.state) * kNumPatrolBehaviours];
        track = q[kTrack] > q[kPatrol] || (q[kTrack] == q[kPatrol] && rng_.Bernoulli(0.5));
      }
      patrol_decision_.behaviour = track ? kTrack : kPatrol;
    }
    if (track) {
      patrol_ = terrain_->StepToward(patrol_, old_robot);
    } else if (!target_cells_.empty()) {
      if (patrol_ == target_cells_[patrol_target_]) {
        patrol_target_ = (patrol_target_ + 1) % static_cast<int>(target_cells_.size());
      }
      patrol_ = terrain_->StepToward(patrol_, target_cells_[patrol_target_]);
    }
    e.caught = robot_ == patrol_ || (robot_ == old_patrol && patrol_ == old_robot);
    if (patrol_decision_.state != 0 && PatrolSeesRobot(robot_)) {
      const int w = m.width;
      patrol_decision_.next_state = static_cast<int32_t>(
          patrol_states_.Encode(robot_ % w - patrol_ % w, robot_ / w - patrol_ / w));
    }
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
