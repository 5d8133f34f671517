// What happened in one environment step. Rewards for every table are derived from these
// events by one function (common/agent/rewards.h), so actors, learner and model never disagree.
#ifndef MNDQ_COMMON_ENV_EVENTS_H_
#define MNDQ_COMMON_ENV_EVENTS_H_

#include <cstdint>
#include <string>

namespace mndq {

// Robot actions (paper §4.1). y grows downward (row index): N is y - 1.
enum Action : int { kNorth = 0, kSouth = 1, kEast = 2, kWest = 3, kStay = 4 };
// How many actions there are: with the stay action O, and without it (N S E W only, when
// Params::stay_action is false; O is the last action, so the others keep their numbers).
inline constexpr int kNumActions = 5;
inline constexpr int kNumMoveActions = 4;
static_assert(kStay == kNumMoveActions && kNumActions == kStay + 1);
inline constexpr int kActionDx[kNumActions] = {0, 0, 1, -1, 0};
inline constexpr int kActionDy[kNumActions] = {-1, 1, 0, 0, 0};
inline constexpr char kActionNames[kNumActions] = {'N', 'S', 'E', 'W', 'O'};

struct StepEvents {
  bool bump : 1 = false;          // move into an obstacle or off the map: the robot stayed
  bool caught : 1 = false;        // robot and patrolman on one cell after the step, or swapped
  bool collected : 1 = false;     // entered_target was not collected before this step
  bool entered_exit : 1 = false;  // the robot moved onto the exit cell
  bool success : 1 = false;       // entered the exit with every target collected: episode ends
  bool timeout : 1 = false;       // max_steps reached without success: episode ends
  // What the robot observed of the patrolman (not the environment's doing: the observer sets
  // it, common/agent/policy.h): seen before and after the step, it ended nearer the robot's old
  // cell. The behaviour j of the conditioned risk table Q_e^j (DESIGN.md §4): track, else patrol.
  bool approached : 1 = false;
  int8_t entered_target = -1;  // index of the target whose cell the robot moved onto, or -1

  int Collisions() const { return int{bump} + int{caught}; }
  bool Done() const { return success || timeout; }
};

// "bump+caught+target:a", or "-" when nothing happened. `letters` names the targets.
std::string DescribeEvents(const StepEvents& events, const char* letters);

}  // namespace mndq

#endif  // MNDQ_COMMON_ENV_EVENTS_H_
