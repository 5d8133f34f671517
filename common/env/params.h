// Every parameter of the task and the learner: Table 1 of the paper and DESIGN.md §1.
//
// One definition per parameter: the lists below. Everything else is generated from them: the
// members of Params and DdpgParams, the gflags of mndq_train and mndq_learner
// (common/cli/run_flags.cc), the conversion to and from proto::Params
// (common/run/proto_convert.cc) and the range checks of ValidateParams. params_test fails when
// proto/mndq.proto or the flag tables of docs/ miss one. To add a parameter: one line here, one
// field in proto::Params (or proto::DdpgParams), one row in the flag table of docs/training.md
// (docs/algorithm.md for the DDPG ones).
//
// X(type, name, default, help, check, rule):
//   type     double, int32 or bool (the gflags type; the member is double, int or bool)
//   name     the member and the flag (the DDPG ones are flags --ddpg_<name>)
//   check    an expression that is true for a valid value `v`; `p` is the struct being checked
//   rule     the error after "--<flag>=<value>: ", when `check` is false
#ifndef MNDQ_COMMON_ENV_PARAMS_H_
#define MNDQ_COMMON_ENV_PARAMS_H_

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "common/env/events.h"
#include "common/env/map.h"

namespace mndq {

// Largest r_o and d_max. The risk states grow as d_max² and the terrain's sight bitmaps as
// r_o² per cell, so an unbounded value (a flag, or a RunConfig from the wire) overflowed int
// and exhausted memory; 128 covers a 64×64 map, corner to corner, in both metrics (on larger
// maps the terrain traces lines of sight once its bitmap would pass 64 MB).
inline constexpr int kMaxSenseRadius = 128;
// Most planning steps per real step: a configuration from the wire or a checkpoint with 10^9
// would stall the learner.
inline constexpr int kMaxPlanningSteps = 1000;

#define MNDQ_TASK_PARAMS(X)                                                                        \
  X(double, alpha, 0.1, "step size α, in (0, 1]", v > 0 && v <= 1, "must be in (0, 1]")            \
  X(double, gamma, 0.95, "discount γ, in [0, 1]", v >= 0 && v <= 1, "must be in [0, 1]")           \
  X(double, epsilon, 0.1, "exploration rate ε, in [0, 1]", v >= 0 && v <= 1, "must be in [0, 1]")  \
  X(int32, planning_steps, 5, "Dyna planning steps n_p per real step (qlearning*: 0)",             \
    v >= 0 && v <= kMaxPlanningSteps, (absl::StrCat("must be in [0, ", kMaxPlanningSteps, "]")))   \
  X(double, observation_radius, 5, "r_o: the patrolman's view and the robot's MNE switch",         \
    v >= 0 && v <= kMaxSenseRadius,                                                                \
    (absl::StrCat("must be a number in [0, ", kMaxSenseRadius, "]")))                              \
  X(int32, sensing_range, -1, "d_max, Manhattan; -1: floor(observation_radius)",                   \
    v >= -1 && v <= kMaxSenseRadius,                                                               \
    (absl::StrCat("must be in [0, ", kMaxSenseRadius, "] (or -1: the observation radius)")))       \
  X(int32, theta_bins, 8, "sectors of the orientation θ in the risk state", v >= 1 && v <= 360,    \
    "must be in [1, 360]")                                                                         \
  X(double, p_track, 0.8, "probability the patrolman tracks a robot it sees", v >= 0 && v <= 1,    \
    "must be in [0, 1]")                                                                           \
  X(double, patrol_epsilon, 0.1,                                                                   \
    "learned patrolman: chance of a random behaviour (patrol or track) when it sees the robot",    \
    v >= 0 && v <= 1, "must be in [0, 1]")                                                         \
  X(double, bump_reward, -10, "reward of a move into an obstacle or off the map",                  \
    std::isfinite(v), "must be finite")                                                            \
  X(double, collision_reward, -10, "reward of being caught by the patrolman", std::isfinite(v),    \
    "must be finite")                                                                              \
  X(double, target_reward, 1, "reward of collecting a target", std::isfinite(v), "must be finite") \
  X(double, exit_reward, 1, "reward of reaching the exit with every target", std::isfinite(v),     \
    "must be finite")                                                                              \
  X(double, step_reward, 0, "reward of every step (a layer's: of every step but a bump)",          \
    std::isfinite(v), "must be finite")                                                            \
  X(int32, max_steps, 0, "steps before an episode times out; 0: 4·W·H", v >= 0,                    \
    "must be >= 0 (0: 4·W·H)")                                                                     \
  X(bool, stay_action, true, "allow the action O (stay); false: N S E W only", true, "")

// The DDPG baseline's own parameters (--algo=ddpg, DESIGN.md §7); its discount is
// Params::gamma.
#define MNDQ_DDPG_PARAMS(X)                                                                   \
  X(int32, hidden, 32, "ddpg: units in each of the two hidden layers", v >= 1 && v <= 4096,   \
    "must be in [1, 4096]")                                                                   \
  X(double, actor_lr, 1e-3, "ddpg: Adam step size of the actor", v > 0 && v <= 1,             \
    "must be in (0, 1]")                                                                      \
  X(double, critic_lr, 1e-3, "ddpg: Adam step size of the critic", v > 0 && v <= 1,           \
    "must be in (0, 1]")                                                                      \
  X(double, tau, 0.005, "ddpg: soft update rate of the target networks", v > 0 && v <= 1,     \
    "must be in (0, 1]")                                                                      \
  X(int32, batch, 32, "ddpg: minibatch size", v >= 1 && v <= 65536, "must be in [1, 65536]")  \
  X(int32, buffer, 100000, "ddpg: replay buffer capacity (transitions)",                      \
    v >= p.batch && v <= 100000000, "must be in [--ddpg_batch, 1e8]")                         \
  X(double, noise, 0.3, "ddpg: std of the Gaussian exploration noise per action component",   \
    v >= 0 && v <= 10, "must be in [0, 10]")                                                  \
  X(int32, warmup, 1000, "ddpg: steps of random actions before learning starts", v >= 0,      \
    "must be >= 0")                                                                           \
  X(int32, train_every, 2, "ddpg: one gradient step per this many environment steps", v >= 1, \
    "must be >= 1")                                                                           \
  X(double, reward_scale, 0.1, "ddpg: rewards are multiplied by this before learning",        \
    v > 0 && std::isfinite(v), "must be a finite number > 0")

// The member type of a parameter of gflags type `type`.
#define MNDQ_PARAM_TYPE(type) MNDQ_PARAM_TYPE_##type
#define MNDQ_PARAM_TYPE_double double
#define MNDQ_PARAM_TYPE_int32 int
#define MNDQ_PARAM_TYPE_bool bool
#define MNDQ_PARAM_MEMBER(type, name, default_value, ...) \
  MNDQ_PARAM_TYPE(type) name = default_value;

struct DdpgParams {
  MNDQ_DDPG_PARAMS(MNDQ_PARAM_MEMBER)
};

// How the patrolman chooses between patrol and track when it sees the robot (DESIGN.md §1):
// learned (the paper's: greedy per episode on its table Q_p, common/env/patrolman.h) or
// scripted (track with probability p_track). The flag --patrolman; not in the lists above
// since it is a word, not a number.
enum class PatrolMode : uint8_t { kLearned = 0, kScripted = 1 };
const char* PatrolModeName(PatrolMode mode);  // "learned", "scripted"
// "learned" or "scripted"; InvalidArgument naming `flag` otherwise.
absl::Status ParsePatrolMode(absl::string_view text, PatrolMode* mode,
                             absl::string_view flag = "patrolman");

struct Params {
  MNDQ_TASK_PARAMS(MNDQ_PARAM_MEMBER)
  PatrolMode patrolman = PatrolMode::kLearned;
  DdpgParams ddpg;
  int NumActions() const { return stay_action ? kNumActions : kNumMoveActions; }
};

// One parameter as the lists define it, for tools and tests that enumerate them.
struct ParamInfo {
  std::string flag;          // "alpha", "ddpg_hidden"
  std::string type;          // "double", "int32", "bool"
  double default_value = 0;  // true is 1
  std::string help;
};
// Every parameter, in the order of the lists (task, then DDPG).
const std::vector<ParamInfo>& ParamTable();

// Checks ranges. Messages name the flag: "--alpha=1.5: must be in (0, 1]".
absl::Status ValidateParams(const Params& params);
absl::Status ValidateDdpgParams(const DdpgParams& params);

// Fills the defaults that depend on the map (sensing_range, max_steps).
Params ResolveParams(Params params, const GridMap& map);

}  // namespace mndq

#endif  // MNDQ_COMMON_ENV_PARAMS_H_
