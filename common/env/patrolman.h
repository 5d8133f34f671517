// The learned patrolman (paper §4.1, §6.1; DESIGN.md §1). When it sees the robot it chooses
// between two behaviours, patrol and track, greedily on its own table Q_p(s_p, b) as the table
// was at the episode's start, ties at random. s_p is the robot's offset from it, exactly (its
// own view; every offset within r_o is a state, 0 when it does not see the robot). It is paid
// −collision_reward when it catches the robot, 0 otherwise (zero-sum with the robot's risk
// reward), and learns by Q-learning with the robot's α and γ from the real transitions only;
// the learner holds Q_p beside the robot's tables (AgentTables::patrol) and broadcasts it.
#ifndef MNDQ_COMMON_ENV_PATROLMAN_H_
#define MNDQ_COMMON_ENV_PATROLMAN_H_

#include <cstdint>
#include <vector>

#include "common/env/params.h"

namespace mndq {

enum PatrolBehaviour : int8_t { kNoBehaviour = -1, kPatrol = 0, kTrack = 1 };
inline constexpr int kNumPatrolBehaviours = 2;
inline constexpr const char* kPatrolBehaviourNames[kNumPatrolBehaviours] = {"patrol", "track"};

// The patrolman's states: 0 (robot not seen), then one per offset (dx, dy) = robot − patrolman
// with |dx|, |dy| <= floor(r_o).
class PatrolStates {
 public:
  explicit PatrolStates(double observation_radius)
      : radius_(static_cast<int>(observation_radius)) {}
  int count() const { return 1 + (2 * radius_ + 1) * (2 * radius_ + 1); }
  // The state of an offset the patrolman sees (within r_o, so within the square).
  int Encode(int dx, int dy) const {
    return 1 + (dy + radius_) * (2 * radius_ + 1) + (dx + radius_);
  }
  // The offset of a state > 0 (Encode's inverse).
  void Decode(int state, int* dx, int* dy) const {
    *dx = (state - 1) % (2 * radius_ + 1) - radius_;
    *dy = (state - 1) / (2 * radius_ + 1) - radius_;
  }

 private:
  int radius_;
};

// The patrolman's choice in one step. state 0: it did not see the robot and chose nothing.
struct PatrolDecision {
  int32_t state = 0;
  int8_t behaviour = kNoBehaviour;
  int32_t next_state = 0;  // what it sees after the step (0: not the robot)
};

// One Q-learning update of Q_p (laid out [s_p][b]) from a real step: `caught` and `done` are the
// step's events. Nothing when the patrolman chose nothing.
inline void LearnPatrol(std::vector<double>& q, const PatrolDecision& d, bool caught, bool done,
                        const Params& p) {
  if (d.state == 0) return;
  double& v = q[static_cast<size_t>(d.state) * kNumPatrolBehaviours + d.behaviour];
  const double reward = caught ? -p.collision_reward : 0;
  double bootstrap = 0;
  if (!done && d.next_state != 0) {
    const double* next = &q[static_cast<size_t>(d.next_state) * kNumPatrolBehaviours];
    bootstrap = p.gamma * (next[0] > next[1] ? next[0] : next[1]);
  }
  v += p.alpha * (reward + bootstrap - v);
}

}  // namespace mndq

#endif  // MNDQ_COMMON_ENV_PATROLMAN_H_
