#include "common/run_flags.h"

#include "absl/strings/str_cat.h"
#include "common/cli.h"
#include "common/map.h"
#include "common/run_files.h"
#include "common/run_setup.h"

DEFINE_string(map, "deploy/maps/scene2_20x20.txt", "map file (format: README, 'Maps')");
DEFINE_string(algo, "mndq", "mndq, exp1, exp2, exp3, qlearning, dynaq, qlearning_mne or ddpg");
DEFINE_uint64(seed, 1, "seed of every random stream of the run");
DEFINE_int32(eval_episodes, 100, "greedy (ε = 0) evaluation episodes after training");
DEFINE_double(alpha, 0.1, "step size α, in (0, 1]");
DEFINE_double(gamma, 0.95, "discount γ, in [0, 1]");
DEFINE_double(epsilon, 0.1, "exploration rate ε, in [0, 1]");
DEFINE_int32(planning_steps, 5, "Dyna planning steps n_p per real step (qlearning*: 0)");
DEFINE_double(observation_radius, 5, "r_o: the patrolman's view and the robot's MNE switch");
DEFINE_int32(sensing_range, -1, "d_max, Manhattan; -1: floor(observation_radius)");
DEFINE_int32(theta_bins, 8, "sectors of the orientation θ in the risk state");
DEFINE_double(p_track, 0.8, "probability the patrolman tracks a robot it sees");
DEFINE_double(bump_reward, -10, "reward of a move into an obstacle or off the map");
DEFINE_double(collision_reward, -10, "reward of being caught by the patrolman");
DEFINE_double(target_reward, 1, "reward of collecting a target");
DEFINE_double(exit_reward, 1, "reward of reaching the exit with every target");
DEFINE_double(step_reward, 0, "reward of every other step");
DEFINE_int32(max_steps, 0, "steps before an episode times out; 0: 4·W·H");
DEFINE_bool(stay_action, true, "allow the action O (stay); false: N S E W only");
// --algo=ddpg only (DESIGN.md §7, README "The DDPG baseline").
DEFINE_int32(ddpg_hidden, 32, "ddpg: units in each of the two hidden layers");
DEFINE_double(ddpg_actor_lr, 1e-3, "ddpg: Adam step size of the actor");
DEFINE_double(ddpg_critic_lr, 1e-3, "ddpg: Adam step size of the critic");
DEFINE_double(ddpg_tau, 0.005, "ddpg: soft update rate of the target networks");
DEFINE_int32(ddpg_batch, 32, "ddpg: minibatch size");
DEFINE_int32(ddpg_buffer, 100000, "ddpg: replay buffer capacity (transitions)");
DEFINE_double(ddpg_noise, 0.3, "ddpg: std of the Gaussian exploration noise per action component");
DEFINE_int32(ddpg_warmup, 1000, "ddpg: steps of random actions before learning starts");
DEFINE_int32(ddpg_train_every, 2, "ddpg: one gradient step per this many environment steps");
DEFINE_double(ddpg_reward_scale, 0.1, "ddpg: rewards are multiplied by this before learning");

namespace mndq {

Params ParamsFromFlags() {
  Params p;
  p.alpha = FLAGS_alpha;
  p.gamma = FLAGS_gamma;
  p.epsilon = FLAGS_epsilon;
  p.planning_steps = FLAGS_planning_steps;
  p.observation_radius = FLAGS_observation_radius;
  p.sensing_range = FLAGS_sensing_range;
  p.theta_bins = FLAGS_theta_bins;
  p.p_track = FLAGS_p_track;
  p.bump_reward = FLAGS_bump_reward;
  p.collision_reward = FLAGS_collision_reward;
  p.target_reward = FLAGS_target_reward;
  p.exit_reward = FLAGS_exit_reward;
  p.step_reward = FLAGS_step_reward;
  p.max_steps = FLAGS_max_steps;
  p.stay_action = FLAGS_stay_action;
  p.ddpg.hidden = FLAGS_ddpg_hidden;
  p.ddpg.actor_lr = FLAGS_ddpg_actor_lr;
  p.ddpg.critic_lr = FLAGS_ddpg_critic_lr;
  p.ddpg.tau = FLAGS_ddpg_tau;
  p.ddpg.batch = FLAGS_ddpg_batch;
  p.ddpg.buffer = FLAGS_ddpg_buffer;
  p.ddpg.noise = FLAGS_ddpg_noise;
  p.ddpg.warmup = FLAGS_ddpg_warmup;
  p.ddpg.train_every = FLAGS_ddpg_train_every;
  p.ddpg.reward_scale = FLAGS_ddpg_reward_scale;
  return p;
}

proto::RunConfig RunConfigFromFlagsOrExit(int episodes) {
  RequireFlag(episodes >= 0, "episodes", episodes, "must be >= 0");
  RequireFlag(FLAGS_eval_episodes >= 0, "eval_episodes", FLAGS_eval_episodes, "must be >= 0");
  if (FLAGS_map.empty()) ExitBadInput(absl::InvalidArgumentError("--map is empty: give a map file"));
  absl::StatusOr<std::string> text = ReadFile(FLAGS_map);
  if (!text.ok()) {
    ExitBadInput(absl::InvalidArgumentError(absl::StrCat("--map: ", text.status().message())));
  }
  absl::StatusOr<GridMap> map = ParseMap(*text, FLAGS_map);
  if (!map.ok()) ExitBadInput(map.status());
  absl::StatusOr<std::unique_ptr<RunSetup>> setup =
      RunSetup::Create(*map, ParamsFromFlags(), FLAGS_algo);
  if (!setup.ok()) ExitBadInput(setup.status());
  return MakeRunConfig(FLAGS_algo, FLAGS_seed, episodes, FLAGS_eval_episodes, FLAGS_map, *text,
                       (*setup)->params());
}

}  // namespace mndq
