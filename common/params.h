// Every parameter of the task and the learner: Table 1 of the paper and DESIGN.md §1.
#ifndef MNDQ_COMMON_PARAMS_H_
#define MNDQ_COMMON_PARAMS_H_

#include "absl/status/status.h"
#include "common/map.h"

namespace mndq {

// The DDPG baseline's own parameters (--algo=ddpg, DESIGN.md §7); its discount is Params::gamma.
struct DdpgParams {
  int hidden = 32;            // units in each of the two hidden layers (actor and critic)
  double actor_lr = 1e-3;     // Adam step size of the actor
  double critic_lr = 1e-3;    // Adam step size of the critic
  double tau = 0.005;         // soft update of the target networks
  int batch = 32;             // minibatch size
  int buffer = 100000;        // replay buffer capacity, transitions
  double noise = 0.3;         // std of the Gaussian exploration noise on each action component
  int warmup = 1000;          // steps of uniformly random actions before learning starts
  int train_every = 2;        // one gradient step per this many environment steps
  double reward_scale = 0.1;  // rewards are multiplied by this before learning
};

struct Params {
  double alpha = 0.1;    // step size α
  double gamma = 0.95;   // discount γ
  double epsilon = 0.1;  // exploration ε
  int planning_steps = 5;          // n_p
  double observation_radius = 5;   // r_o, Euclidean: the patrolman's view, the MNE switch
  int sensing_range = -1;          // d_max, Manhattan; -1: floor(r_o)
  int theta_bins = 8;              // sectors of θ in the risk state
  double p_track = 0.8;            // patrolman tracks with this probability when it sees the robot
  double bump_reward = -10;
  double collision_reward = -10;
  double target_reward = 1;
  double exit_reward = 1;
  double step_reward = 0;
  int max_steps = 0;               // 0: 4·W·H
  bool stay_action = true;         // false: actions N S E W only (the Dyna maze)

  DdpgParams ddpg;
  int NumActions() const { return stay_action ? 5 : 4; }
};

// Largest r_o and d_max. The risk states grow as d_max² and the terrain's sight bitmaps as
// r_o² per cell, so an unbounded value (a flag, or a RunConfig from the wire) overflowed int
// and exhausted memory; 128 covers a 64×64 map, corner to corner, in both metrics.
inline constexpr int kMaxSenseRadius = 128;

// Checks ranges. Messages name the flag: "--alpha=1.5: must be in (0, 1]".
absl::Status ValidateParams(const Params& params);
absl::Status ValidateDdpgParams(const DdpgParams& params);

// Fills the defaults that depend on the map (sensing_range, max_steps).
Params ResolveParams(Params params, const GridMap& map);

}  // namespace mndq

#endif  // MNDQ_COMMON_PARAMS_H_
