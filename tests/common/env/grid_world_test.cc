// The grid world's rules (DESIGN.md §1), one by one on tiny hand-made maps, then random
// rollouts on the bundled maps checking the invariants and the reward bookkeeping.
#include "common/env/grid_world.h"

#include <cstdlib>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "common/agent/rewards.h"
#include "common/util/files.h"
#include "gtest/gtest.h"

namespace mndq {
namespace {

using XY = std::pair<int, int>;

struct World {
  GridMap map;
  Params params;
  std::shared_ptr<const Terrain> terrain;
  std::unique_ptr<GridWorld> env;

  XY robot() const { return {env->robot() % map.width, env->robot() / map.width}; }
  XY patrol(int i = 0) const {
    return {env->patrols()[i] % map.width, env->patrols()[i] / map.width};
  }
  int At(int x, int y) const { return map.Index({x, y}); }
};

// The scripted patrolman (the rules these tests pin down; the learned one: its own tests).
Params Scripted() {
  Params p;
  p.patrolman = PatrolMode::kScripted;
  return p;
}

// A world on `text` with `params` resolved. Null (and a test failure) when the map is bad.
std::unique_ptr<World> MakeWorld(const std::string& text, Params params = Scripted(),
                                 uint64_t seed = 7) {
  absl::StatusOr<GridMap> map = ParseMap(text, "grid_world_test");
  if (!map.ok()) {
    ADD_FAILURE() << map.status();
    return nullptr;
  }
  auto w = std::make_unique<World>();
  w->map = *map;
  w->params = ResolveParams(params, w->map);
  w->terrain = MakeTerrain(w->map, w->params);
  w->env = std::make_unique<GridWorld>(w->terrain, w->params, Rng(seed, 0, Stream::kEnvironment));
  return w;
}

std::unique_ptr<World> LoadWorld(const std::string& name, Params params, uint64_t seed) {
  absl::StatusOr<std::string> text = ReadFile(std::string(MNDQ_SOURCE_DIR "/deploy/maps/") + name);
  if (!text.ok()) {
    ADD_FAILURE() << text.status();
    return nullptr;
  }
  return MakeWorld(*text, params, seed);
}

// An open w×h map with the robot, the patrolman and the exit at the given cells.
std::string OpenMap(int w, int h, XY robot, XY patrol, XY exit) {
  std::string text;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const XY c{x, y};
      text += c == robot ? 'R' : c == patrol ? 'P' : c == exit ? 'E' : '.';
    }
    text += '\n';
  }
  return text;
}

Params NoTracking() {
  Params p = Scripted();
  p.p_track = 0;
  return p;
}

Params AlwaysTracking() {
  Params p = Scripted();
  p.p_track = 1;
  return p;
}

// ---------------------------------------------------------------------------------------------
// Robot moves.

TEST(GridWorldTest, MoveOffTheMapIsABump) {
  // No targets and no P: no patrolman.
  auto w = MakeWorld(
      "R..\n"
      "..E\n");
  ASSERT_NE(w, nullptr);
  ASSERT_FALSE(w->map.HasPatrolman());
  GridWorld& env = *w->env;
  struct Move {
    int action;
    bool bump;
    XY after;
  };
  const Move moves[] = {
      {kNorth, true, {0, 0}}, {kWest, true, {0, 0}},  {kEast, false, {1, 0}},
      {kEast, false, {2, 0}}, {kEast, true, {2, 0}},  {kNorth, true, {2, 0}},
      {kWest, false, {1, 0}}, {kWest, false, {0, 0}}, {kSouth, false, {0, 1}},
      {kSouth, true, {0, 1}}, {kWest, true, {0, 1}},  {kStay, false, {0, 1}},
  };
  int step = 0;
  for (const Move& m : moves) {
    ++step;
    const StepEvents e = env.Step(m.action);
    EXPECT_EQ(e.bump, m.bump) << "step " << step << " action " << kActionNames[m.action];
    EXPECT_EQ(w->robot(), m.after) << "step " << step;
    EXPECT_FALSE(e.caught);
    EXPECT_FALSE(e.entered_exit);
    EXPECT_EQ(e.entered_target, -1);
    EXPECT_EQ(e.Collisions(), m.bump ? 1 : 0);
    EXPECT_FALSE(env.Done());
    EXPECT_EQ(env.steps(), step);
  }
}

TEST(GridWorldTest, MoveIntoAnObstacleIsABump) {
  auto w = MakeWorld(
      "R#.\n"
      "..E\n");
  ASSERT_NE(w, nullptr);
  GridWorld& env = *w->env;
  EXPECT_TRUE(env.Step(kEast).bump);
  EXPECT_EQ(w->robot(), XY(0, 0));
  EXPECT_FALSE(env.Step(kSouth).bump);
  EXPECT_EQ(w->robot(), XY(0, 1));
  EXPECT_FALSE(env.Step(kEast).bump);
  EXPECT_EQ(w->robot(), XY(1, 1));
  EXPECT_TRUE(env.Step(kNorth).bump) << "the wall is above";
  EXPECT_EQ(w->robot(), XY(1, 1));
}

TEST(GridWorldTest, ResetRestoresTheStart) {
  auto w = MakeWorld(
      "Ra..........\n"
      "...........E\n",
      NoTracking());
  ASSERT_NE(w, nullptr);
  GridWorld& env = *w->env;
  env.Step(kEast);
  env.Step(kSouth);
  ASSERT_EQ(env.collected(), 1u);
  env.Reset();
  EXPECT_EQ(w->robot(), XY(0, 0));
  EXPECT_EQ(w->patrol(), XY(11, 1));
  EXPECT_EQ(env.collected(), 0u);
  EXPECT_EQ(env.steps(), 0);
  EXPECT_FALSE(env.Done());
}

// ---------------------------------------------------------------------------------------------
// Targets and the exit.

TEST(GridWorldTest, EnteringATargetCollectsItOnce) {
  // b is next to the robot, a two cells further; the patrolman walks from E toward a, far away.
  auto w = MakeWorld(
      "Rb.a........\n"
      "...........E\n",
      NoTracking());
  ASSERT_NE(w, nullptr);
  GridWorld& env = *w->env;
  EXPECT_EQ(env.all_targets(), 0b11u);

  StepEvents e = env.Step(kEast);  // onto b: target index 1 (alphabetical)
  EXPECT_EQ(e.entered_target, 1);
  EXPECT_TRUE(e.collected);
  EXPECT_FALSE(e.entered_exit);
  EXPECT_EQ(env.collected(), 0b10u);

  e = env.Step(kStay);  // staying on b enters nothing
  EXPECT_EQ(e.entered_target, -1);
  EXPECT_FALSE(e.collected);

  e = env.Step(kWest);
  EXPECT_EQ(e.entered_target, -1);
  EXPECT_FALSE(e.collected);

  e = env.Step(kEast);  // back onto b: entered, but nothing new collected
  EXPECT_EQ(e.entered_target, 1);
  EXPECT_FALSE(e.collected);
  EXPECT_EQ(env.collected(), 0b10u);

  env.Step(kEast);
  e = env.Step(kEast);  // onto a: index 0
  EXPECT_EQ(e.entered_target, 0);
  EXPECT_TRUE(e.collected);
  EXPECT_EQ(env.collected(), 0b11u);
  EXPECT_FALSE(e.caught);
  EXPECT_FALSE(env.Done()) << "collecting everything is not the end: the exit is";
}

TEST(GridWorldTest, ExitBeforeAllTargetsDoesNotEndTheEpisode) {
  // The patrolman walks onto a (its only target) and stays there.
  auto w = MakeWorld(
      "RE.........a\n"
      "...........P\n",
      NoTracking());
  ASSERT_NE(w, nullptr);
  GridWorld& env = *w->env;
  StepEvents e = env.Step(kEast);
  EXPECT_TRUE(e.entered_exit);
  EXPECT_FALSE(e.success);
  EXPECT_FALSE(e.Done());
  EXPECT_FALSE(env.Done());
  EXPECT_EQ(e.entered_target, -1);

  e = env.Step(kStay);  // staying on the exit does not enter it again
  EXPECT_FALSE(e.entered_exit);
  EXPECT_FALSE(env.Done());

  env.Step(kWest);
  e = env.Step(kEast);
  EXPECT_TRUE(e.entered_exit);
  EXPECT_FALSE(e.success);
  EXPECT_FALSE(env.Done());
  EXPECT_EQ(env.steps(), 4);
}

TEST(GridWorldTest, ExitAfterAllTargetsIsSuccess) {
  auto w = MakeWorld(
      "aRE.......\n"
      ".........P\n",
      NoTracking());
  ASSERT_NE(w, nullptr);
  GridWorld& env = *w->env;
  StepEvents e = env.Step(kWest);
  EXPECT_TRUE(e.collected);
  EXPECT_FALSE(env.Done());
  e = env.Step(kEast);
  EXPECT_FALSE(env.Done());
  e = env.Step(kEast);
  EXPECT_TRUE(e.entered_exit);
  EXPECT_TRUE(e.success);
  EXPECT_FALSE(e.timeout);
  EXPECT_FALSE(e.caught);
  EXPECT_TRUE(e.Done());
  EXPECT_TRUE(env.Done());
  EXPECT_EQ(env.steps(), 3);
}

TEST(GridWorldTest, WithoutTargetsTheExitIsSuccessAtOnce) {
  auto w = MakeWorld("R.E\n");
  ASSERT_NE(w, nullptr);
  EXPECT_FALSE(w->env->Step(kEast).success);
  const StepEvents e = w->env->Step(kEast);
  EXPECT_TRUE(e.entered_exit);
  EXPECT_TRUE(e.success);
  EXPECT_TRUE(w->env->Done());
}

TEST(GridWorldTest, TimeoutAtMaxSteps) {
  Params p = Scripted();
  p.max_steps = 3;
  auto w = MakeWorld("R.E\n", p);
  ASSERT_NE(w, nullptr);
  GridWorld& env = *w->env;
  EXPECT_FALSE(env.Step(kStay).timeout);
  EXPECT_FALSE(env.Done());
  EXPECT_FALSE(env.Step(kWest).timeout);  // a bump is a step too
  EXPECT_FALSE(env.Done());
  const StepEvents e = env.Step(kStay);
  EXPECT_TRUE(e.timeout);
  EXPECT_FALSE(e.success);
  EXPECT_TRUE(e.Done());
  EXPECT_TRUE(env.Done());
  EXPECT_EQ(env.steps(), 3);
}

TEST(GridWorldTest, SuccessOnTheLastStepIsNotATimeout) {
  Params p = Scripted();
  p.max_steps = 2;
  auto w = MakeWorld("R.E\n", p);
  ASSERT_NE(w, nullptr);
  w->env->Step(kEast);
  const StepEvents e = w->env->Step(kEast);
  EXPECT_TRUE(e.success);
  EXPECT_FALSE(e.timeout);
  EXPECT_TRUE(w->env->Done());
}

TEST(GridWorldTest, DefaultMaxStepsIsFourTimesTheArea) {
  auto w = MakeWorld("R..\n..E\n");
  ASSERT_NE(w, nullptr);
  ASSERT_EQ(w->params.max_steps, 24);
  for (int i = 1; i < 24; ++i) {
    ASSERT_FALSE(w->env->Step(kStay).timeout) << i;
  }
  EXPECT_TRUE(w->env->Step(kStay).timeout);
}

// ---------------------------------------------------------------------------------------------
// Caught.

TEST(GridWorldTest, CaughtOnTheSameCell) {
  // The patrolman (no targets: it only moves to track) steps onto the cell the robot enters.
  auto w = MakeWorld(
      "R.P\n"
      "..E\n",
      AlwaysTracking());
  ASSERT_NE(w, nullptr);
  const StepEvents e = w->env->Step(kEast);
  EXPECT_EQ(w->robot(), XY(1, 0));
  EXPECT_EQ(w->patrol(), XY(1, 0));
  EXPECT_TRUE(e.caught);
  EXPECT_FALSE(e.bump);
  EXPECT_EQ(e.Collisions(), 1);
  EXPECT_FALSE(w->env->Done()) << "being caught does not end the episode";
}

TEST(GridWorldTest, CaughtWhenThePatrolmanStepsOntoAStandingRobot) {
  auto w = MakeWorld(
      "RP.\n"
      "..E\n",
      AlwaysTracking());
  ASSERT_NE(w, nullptr);
  const StepEvents e = w->env->Step(kStay);
  EXPECT_EQ(w->patrol(), XY(0, 0));
  EXPECT_TRUE(e.caught);
}

TEST(GridWorldTest, CaughtOnASwap) {
  // Both move at once: the robot steps east onto the patrolman's cell while the patrolman steps
  // west onto the robot's start-of-step cell.
  auto w = MakeWorld(
      "RP.\n"
      "..E\n",
      AlwaysTracking());
  ASSERT_NE(w, nullptr);
  const StepEvents e = w->env->Step(kEast);
  EXPECT_EQ(w->robot(), XY(1, 0));
  EXPECT_EQ(w->patrol(), XY(0, 0));
  EXPECT_TRUE(e.caught);
}

TEST(GridWorldTest, NotCaughtWhenTheRobotLeavesTheCellThePatrolmanEnters) {
  auto w = MakeWorld(
      "RP.\n"
      "..E\n",
      AlwaysTracking());
  ASSERT_NE(w, nullptr);
  const StepEvents e = w->env->Step(kSouth);
  EXPECT_EQ(w->robot(), XY(0, 1));
  EXPECT_EQ(w->patrol(), XY(0, 0)) << "it went for where the robot was";
  EXPECT_FALSE(e.caught);
}

TEST(GridWorldTest, BumpAndCaughtInOneStep) {
  auto w = MakeWorld(
      "RP.\n"
      "..E\n",
      AlwaysTracking());
  ASSERT_NE(w, nullptr);
  const StepEvents e = w->env->Step(kNorth);
  EXPECT_TRUE(e.bump);
  EXPECT_TRUE(e.caught);
  EXPECT_EQ(e.Collisions(), 2);
}

// ---------------------------------------------------------------------------------------------
// The patrolman.

// Targets in file order c, a, b; the patrolman takes them a, b, c. The robot stays at (0,2),
// off every patrol path.
constexpr char kPatrolMap[] =
    "c...a\n"
    ".....\n"
    "R.b.E\n";

// The patrolman's cells, step 1 on, along shortest paths with the N, S, E, W tie order:
// E(4,2) -> a(4,0) -> b(2,2) -> c(0,0) -> a(4,0) -> b -> ...
const std::vector<XY>& PatrolPath() {
  static const std::vector<XY> path = {
      {4, 1}, {4, 0},                  // to a (step 2)
      {4, 1}, {4, 2}, {3, 2}, {2, 2},  // to b (step 6)
      {2, 1}, {2, 0}, {1, 0}, {0, 0},  // to c (step 10)
      {1, 0}, {2, 0}, {3, 0}, {4, 0},  // to a (step 14)
      {4, 1}, {4, 2}, {3, 2}, {2, 2},  // to b (step 18)
  };
  return path;
}

void ExpectPatrols(World& w, int laps) {
  const std::vector<XY>& path = PatrolPath();
  // After step 2 the tour a -> b -> c -> a is 12 steps long.
  for (int step = 1; step <= 2 + 12 * laps; ++step) {
    const StepEvents e = w.env->Step(kStay);
    const XY want =
        step <= static_cast<int>(path.size()) ? path[step - 1] : path[(step - 3) % 12 + 2];
    ASSERT_EQ(w.patrol(), want) << "step " << step;
    ASSERT_FALSE(e.caught) << "step " << step;
  }
}

TEST(GridWorldTest, PatrolmanPatrolsTargetsInAlphabeticalOrder) {
  auto w = MakeWorld(kPatrolMap, NoTracking());
  ASSERT_NE(w, nullptr);
  ASSERT_EQ(w->patrol(), XY(4, 2)) << "it starts at the exit";
  ExpectPatrols(*w, 4);  // 50 steps, within max_steps = 60
}

TEST(GridWorldTest, PatrolmanPatrolsWhenTheRobotIsOutOfView) {
  // Every patrol cell is more than 1.5 from the robot at (0,2), so even p_track = 1 patrols.
  Params p = AlwaysTracking();
  p.observation_radius = 1.5;
  auto w = MakeWorld(kPatrolMap, p);
  ASSERT_NE(w, nullptr);
  ExpectPatrols(*w, 4);  // 50 steps, within max_steps = 60
}

TEST(GridWorldTest, PatrolFollowsShortestPathsOnScene2) {
  auto w = LoadWorld("scene2_20x20.txt", NoTracking(), 3);
  ASSERT_NE(w, nullptr);
  const Terrain& t = *w->terrain;
  std::vector<int> targets;
  for (const Cell& c : w->map.targets) targets.push_back(w->map.Index(c));
  ASSERT_EQ(targets.size(), 3u);
  const int width = w->map.width;

  int goal = 0;
  int at = w->env->patrols()[0];
  std::vector<int> visits;  // the targets reached, in order
  for (int step = 1; step <= 600; ++step) {
    w->env->Step(kStay);
    const int next = w->env->patrols()[0];
    ASSERT_EQ(std::abs(next % width - at % width) + std::abs(next / width - at / width), 1)
        << "one step per step, step " << step;
    ASSERT_EQ(t.TargetDistance(goal, next), t.TargetDistance(goal, at) - 1)
        << "toward target " << goal << ", step " << step;
    at = next;
    if (at == targets[goal]) {
      visits.push_back(goal);
      goal = (goal + 1) % 3;
    }
  }
  ASSERT_GE(visits.size(), 6u) << "two laps at least";
  for (size_t i = 0; i < visits.size(); ++i) EXPECT_EQ(visits[i], static_cast<int>(i % 3));
}

TEST(GridWorldTest, TrackingStepsTowardTheRobotsStartOfStepCell) {
  auto w = MakeWorld(
      "....E\n"
      "R..P.\n"
      ".....\n",
      AlwaysTracking());
  ASSERT_NE(w, nullptr);
  GridWorld& env = *w->env;
  // The robot steps S from (0,1). Toward its new cell (0,2) the first step would be S to (3,2);
  // toward where it was, (0,1), it is W to (2,1).
  StepEvents e = env.Step(kSouth);
  EXPECT_EQ(w->patrol(), XY(2, 1));
  EXPECT_FALSE(e.caught);
  e = env.Step(kStay);
  EXPECT_EQ(w->patrol(), XY(2, 2));
  EXPECT_FALSE(e.caught);
  e = env.Step(kStay);
  EXPECT_EQ(w->patrol(), XY(1, 2));
  EXPECT_FALSE(e.caught);
  e = env.Step(kStay);
  EXPECT_EQ(w->patrol(), XY(0, 2));
  EXPECT_TRUE(e.caught);
}

TEST(GridWorldTest, ObservationRadiusIsEuclidean) {
  Params p = AlwaysTracking();
  p.observation_radius = 3;
  struct Case {
    XY patrol;  // the robot is at (3,3); no targets, so the patrolman moves only to track
    bool tracks;
  };
  const Case cases[] = {
      {{5, 5}, true},   // Euclidean 2.83 (Manhattan 4 would say no)
      {{6, 3}, true},   // exactly 3
      {{3, 0}, true},   // exactly 3, north
      {{6, 4}, false},  // Euclidean 3.16 (Chebyshev 3 would say yes)
      {{0, 1}, false},  // Euclidean 3.61
  };
  for (const Case& c : cases) {
    auto w = MakeWorld(OpenMap(7, 7, {3, 3}, c.patrol, {6, 6}), p);
    ASSERT_NE(w, nullptr);
    w->env->Step(kStay);
    EXPECT_EQ(w->patrol() != c.patrol, c.tracks)
        << "patrolman at (" << c.patrol.first << "," << c.patrol.second << ")";
  }
}

TEST(GridWorldTest, ViewIsJudgedAtTheStartOfTheStep) {
  Params p = AlwaysTracking();
  p.observation_radius = 3;
  // In view (3 away) at the start, out of view (4 away) after the robot's move: it tracks.
  auto leaving = MakeWorld(OpenMap(8, 2, {3, 0}, {6, 0}, {7, 1}), p);
  ASSERT_NE(leaving, nullptr);
  leaving->env->Step(kWest);
  EXPECT_EQ(leaving->patrol(), XY(5, 0));
  // Out of view at the start, in view after the move: it does not (no targets: it stays).
  auto arriving = MakeWorld(OpenMap(8, 2, {2, 0}, {6, 0}, {7, 1}), p);
  ASSERT_NE(arriving, nullptr);
  arriving->env->Step(kEast);
  EXPECT_EQ(arriving->patrol(), XY(6, 0));
}

TEST(GridWorldTest, AWallBlockingLineOfSightStopsTracking) {
  auto blocked = MakeWorld(
      ".....\n"
      "R.#.P\n"
      "....E\n",
      AlwaysTracking());
  ASSERT_NE(blocked, nullptr);
  blocked->env->Step(kStay);
  EXPECT_EQ(blocked->patrol(), XY(4, 1)) << "does not see the robot behind the wall";

  auto open = MakeWorld(
      ".....\n"
      "R...P\n"
      "....E\n",
      AlwaysTracking());
  ASSERT_NE(open, nullptr);
  open->env->Step(kStay);
  EXPECT_EQ(open->patrol(), XY(3, 1)) << "the same without the wall: it tracks";
}

// On "R.P / ..E" (no targets: a patrolman that does not track stays): the share of `trials`
// first steps, the robot staying, in which the patrolman tracked (stepped west), each
// decision recorded as such.
double TrackedShare(World& w, int trials) {
  int tracked = 0;
  for (int i = 0; i < trials; ++i) {
    w.env->Reset();
    w.env->Step(kStay);
    const bool track = w.patrol() != XY(2, 0);
    EXPECT_EQ(w.patrol(), track ? XY(1, 0) : XY(2, 0));
    EXPECT_EQ(w.env->patrol_decision().behaviour, track ? kTrack : kPatrol);
    tracked += track;
  }
  return static_cast<double>(tracked) / trials;
}

TEST(GridWorldTest, TracksWithProbabilityPTrack) {
  Params p = Scripted();
  p.p_track = 0.3;
  auto w = MakeWorld(
      "R.P\n"
      "..E\n",
      p, 11);
  ASSERT_NE(w, nullptr);
  // Binomial(4000, 0.3): standard deviation 0.0072; allow about 4 of them.
  EXPECT_NEAR(TrackedShare(*w, 4000), 0.3, 0.03);
}

// The learned patrolman (common/env/patrolman.h): greedy on the table it was given, ties at
// random, its decision recorded for the learner.
Params GreedyPatrolman() {
  Params p;
  p.patrol_epsilon = 0;
  return p;
}

TEST(GridWorldTest, LearnedPatrolmanIsGreedyOnTheTableItWasGiven) {
  auto w = MakeWorld("R.P\n..E\n", GreedyPatrolman(), 11);
  ASSERT_NE(w, nullptr);
  GridWorld& env = *w->env;
  const int state = env.patrol_states().Encode(-2, 0);  // the robot 2 west of it
  std::vector<double> q(env.patrol_states().count() * kNumPatrolBehaviours, 0.0);
  q[state * kNumPatrolBehaviours + kTrack] = 1.0;
  env.SetPatrolValues(q);
  q[state * kNumPatrolBehaviours + kTrack] = -1.0;  // a copy: the episode's table stays
  for (int i = 0; i < 100; ++i) {
    env.Reset();
    env.Step(kStay);
    ASSERT_EQ(w->patrol(), XY(1, 0));
    EXPECT_EQ(env.patrol_decision().state, state);
    EXPECT_EQ(env.patrol_decision().behaviour, kTrack);
    EXPECT_EQ(env.patrol_decision().next_state, env.patrol_states().Encode(-1, 0));
  }
  env.SetPatrolValues(q);  // now patrol is worth more: it stays (no targets to patrol)
  for (int i = 0; i < 100; ++i) {
    env.Reset();
    env.Step(kStay);
    ASSERT_EQ(w->patrol(), XY(2, 0));
    EXPECT_EQ(env.patrol_decision().behaviour, kPatrol);
  }
}

TEST(GridWorldTest, LearnedPatrolmanBreaksTiesAtRandom) {
  auto w = MakeWorld("R.P\n..E\n", GreedyPatrolman(), 11);
  ASSERT_NE(w, nullptr);
  // Binomial(4000, 0.5): standard deviation 0.0079; about 4 of them.
  EXPECT_NEAR(TrackedShare(*w, 4000), 0.5, 0.032);
}

// --patrol_epsilon: with that chance a random behaviour; else the greedy one (track here).
TEST(GridWorldTest, LearnedPatrolmanExploresAtPatrolEpsilon) {
  Params p;
  p.patrol_epsilon = 0.4;
  auto w = MakeWorld("R.P\n..E\n", p, 11);
  ASSERT_NE(w, nullptr);
  std::vector<double> q(w->env->patrol_states().count() * kNumPatrolBehaviours, 0.0);
  q[w->env->patrol_states().Encode(-2, 0) * kNumPatrolBehaviours + kTrack] = 1.0;
  w->env->SetPatrolValues(q);
  // P(track) = 0.6 + 0.4 / 2 = 0.8; Binomial(4000, 0.8): standard deviation 0.0063.
  EXPECT_NEAR(TrackedShare(*w, 4000), 0.8, 0.026);
}

TEST(GridWorldTest, PatrolmanThatDoesNotSeeTheRobotChoosesNothing) {
  auto w = MakeWorld(OpenMap(9, 1, {0, 0}, {8, 0}, {4, 0}), Params{});
  ASSERT_NE(w, nullptr);
  w->env->Step(kStay);
  EXPECT_EQ(w->env->patrol_decision().state, 0);
  EXPECT_EQ(w->env->patrol_decision().behaviour, kNoBehaviour);
}

TEST(PatrolmanTest, LearnsItsZeroSumReward) {
  Params p;
  p.alpha = 0.5;
  p.gamma = 0.9;
  std::vector<double> q(6 * kNumPatrolBehaviours, 0.0);
  q[3 * 2 + kPatrol] = 4.0;  // V(s' = 3) = 4
  LearnPatrol(q, {.state = 1, .behaviour = kTrack, .next_state = 0}, /*caught=*/true,
              /*done=*/false, p);
  EXPECT_DOUBLE_EQ(q[1 * 2 + kTrack], 0.5 * 10.0);  // −collision_reward = +10
  LearnPatrol(q, {.state = 2, .behaviour = kPatrol, .next_state = 3}, false, false, p);
  EXPECT_DOUBLE_EQ(q[2 * 2 + kPatrol], 0.5 * 0.9 * 4.0);
  LearnPatrol(q, {.state = 2, .behaviour = kTrack, .next_state = 3}, false, /*done=*/true, p);
  EXPECT_DOUBLE_EQ(q[2 * 2 + kTrack], 0.0);  // the episode ended: no bootstrap
  const std::vector<double> before = q;
  LearnPatrol(q, {}, true, false, p);  // it chose nothing
  EXPECT_EQ(q, before);
}

// ---------------------------------------------------------------------------------------------
// The robot's sensor.

TEST(GridWorldTest, SensePatrolUsesManhattanRange) {
  Params p = Scripted();
  p.sensing_range = 3;
  struct Case {
    XY patrol;  // the robot is at (3,3)
    bool seen;
  };
  const Case cases[] = {
      {{5, 4}, true},   // (2, 1)
      {{2, 1}, true},   // (-1, -2)
      {{6, 3}, true},   // (3, 0): on the range
      {{3, 0}, true},   // (0, -3)
      {{5, 5}, false},  // (2, 2): Manhattan 4, though Euclidean 2.83
      {{0, 2}, false},  // (-3, -1)
  };
  for (const Case& c : cases) {
    auto w = MakeWorld(OpenMap(7, 7, {3, 3}, c.patrol, {6, 6}), p);
    ASSERT_NE(w, nullptr);
    int dx = 99, dy = 99;
    const bool seen = w->env->SensePatrol(&dx, &dy);
    EXPECT_EQ(seen, c.seen) << "patrolman at (" << c.patrol.first << "," << c.patrol.second << ")";
    if (seen) {
      EXPECT_EQ(dx, c.patrol.first - 3);
      EXPECT_EQ(dy, c.patrol.second - 3);
    }
  }
}

TEST(GridWorldTest, SensingRangeDefaultsToTheFloorOfTheObservationRadius) {
  Params p = Scripted();
  p.observation_radius = 2.5;
  auto near = MakeWorld(OpenMap(7, 7, {3, 3}, {5, 3}, {6, 6}), p);
  auto far = MakeWorld(OpenMap(7, 7, {3, 3}, {3, 6}, {6, 6}), p);
  ASSERT_NE(near, nullptr);
  ASSERT_NE(far, nullptr);
  ASSERT_EQ(near->params.sensing_range, 2);
  int dx, dy;
  EXPECT_TRUE(near->env->SensePatrol(&dx, &dy));
  EXPECT_FALSE(far->env->SensePatrol(&dx, &dy));
}

TEST(GridWorldTest, SensePatrolNeedsLineOfSight) {
  auto w = MakeWorld(
      "R#P\n"
      "..E\n");
  ASSERT_NE(w, nullptr);
  int dx, dy;
  EXPECT_FALSE(w->env->SensePatrol(&dx, &dy)) << "the wall is between them";
}

TEST(GridWorldTest, SensePatrolFollowsTheRobotsMoves) {
  Params p = NoTracking();
  p.sensing_range = 3;
  // The patrolman has no targets: it stays at (4,0).
  auto w = MakeWorld("R...P\n....E\n", p);
  ASSERT_NE(w, nullptr);
  int dx = 0, dy = 0;
  EXPECT_FALSE(w->env->SensePatrol(&dx, &dy)) << "4 away";
  w->env->Step(kEast);
  ASSERT_TRUE(w->env->SensePatrol(&dx, &dy));
  EXPECT_EQ(dx, 3);
  EXPECT_EQ(dy, 0);
  w->env->Step(kEast);
  ASSERT_TRUE(w->env->SensePatrol(&dx, &dy));
  EXPECT_EQ(dx, 2);
  EXPECT_EQ(dy, 0);
  w->env->Step(kSouth);
  ASSERT_TRUE(w->env->SensePatrol(&dx, &dy));
  EXPECT_EQ(dx, 2);
  EXPECT_EQ(dy, -1);
}

// ---------------------------------------------------------------------------------------------
// Several patrolmen.

TEST(SeveralPatrolmenTest, EachPatrolsOnItsOwnPhase) {
  // 4 targets, 2 patrolmen: patrolman 0 starts toward a, patrolman 1 toward c (floor(1·4/2)).
  auto w = MakeWorld(
      "R.......\n"
      "a......b\n"
      "...PP...\n"
      "d......c\n"
      ".......E\n",
      NoTracking());
  ASSERT_NE(w, nullptr);
  ASSERT_EQ(w->map.NumPatrolmen(), 2);
  std::vector<XY> first, second;
  for (int step = 0; step < 6; ++step) {
    w->env->Step(kStay);
    first.push_back(w->patrol(0));
    second.push_back(w->patrol(1));
  }
  // Shortest paths, N S E W order at ties: (3,2) to a=(0,1) and (4,2) to c=(7,3).
  EXPECT_EQ(first, (std::vector<XY>{{3, 1}, {2, 1}, {1, 1}, {0, 1}, {1, 1}, {2, 1}}))
      << "a, then on to b";
  EXPECT_EQ(second, (std::vector<XY>{{4, 3}, {5, 3}, {6, 3}, {7, 3}, {6, 3}, {5, 3}}))
      << "c, then on to d";
}

TEST(SeveralPatrolmenTest, CaughtByAnyAndSensedIsTheNearest) {
  // Robot at (3,2); patrolmen at (0,2) (3 away), (3,0) (2 away) and (7,2) (4 away).
  Params p = NoTracking();
  p.observation_radius = 5;
  auto w = MakeWorld(
      "...P...a\n"
      "........\n"
      "P..R...P\n"
      "........\n"
      ".......E\n",
      p);
  ASSERT_NE(w, nullptr);
  ASSERT_EQ(w->map.NumPatrolmen(), 3);
  int dx = 0, dy = 0;
  ASSERT_TRUE(w->env->SensePatrol(&dx, &dy));
  EXPECT_EQ(dx, 0);
  EXPECT_EQ(dy, -2) << "the nearest of the three";
  // Each patrols toward a = (7,0): (3,0) east, (0,2) and (7,2) north (N before E at ties).
  EXPECT_FALSE(w->env->Step(kNorth).caught);  // robot to (3,1)
  EXPECT_EQ(w->patrol(0), (XY{4, 0}));
  EXPECT_EQ(w->patrol(1), (XY{0, 1}));
  EXPECT_EQ(w->patrol(2), (XY{7, 1}));
  ASSERT_TRUE(w->env->SensePatrol(&dx, &dy));
  EXPECT_EQ(dx, 1);
  EXPECT_EQ(dy, -1);

  // Caught by the second patrolman: from (0,1) toward a its first step is north, onto the
  // robot's cell (the first one patrols east along row 0).
  auto w2 = MakeWorld(
      "R.P....a\n"
      "P.......\n"
      ".......E\n",
      NoTracking());
  ASSERT_NE(w2, nullptr);
  const StepEvents e = w2->env->Step(kStay);
  EXPECT_EQ(w2->patrol(0), (XY{3, 0}));
  EXPECT_EQ(w2->patrol(1), (XY{0, 0}));
  EXPECT_TRUE(e.caught);
}

TEST(SeveralPatrolmenTest, TheTransitionCarriesTheNearestDecision) {
  // Both see the robot (r_o 5); the one at (5,2) is 2 away, the one at (0,2) is 3 away.
  Params p = AlwaysTracking();
  p.observation_radius = 5;
  auto w = MakeWorld(
      "......a\n"
      ".......\n"
      "P..R.P.\n"
      ".......\n"
      "......E\n",
      p);
  ASSERT_NE(w, nullptr);
  w->env->Step(kStay);
  const PatrolDecision& d = w->env->patrol_decision();
  const PatrolStates states(w->params.observation_radius);
  EXPECT_EQ(d.state, states.Encode(-2, 0)) << "the robot seen from (5,2)";
  EXPECT_EQ(d.behaviour, kTrack);
  EXPECT_EQ(d.next_state, states.Encode(-1, 0));
  EXPECT_EQ(w->patrol(0), (XY{1, 2})) << "both tracked";
  EXPECT_EQ(w->patrol(1), (XY{4, 2}));
}

TEST(GridWorldTest, NoPatrolmanIsNeverSensed) {
  auto w = MakeWorld("R.E\n");
  ASSERT_NE(w, nullptr);
  int dx, dy;
  EXPECT_FALSE(w->env->SensePatrol(&dx, &dy));
  w->env->Step(kEast);
  EXPECT_FALSE(w->env->SensePatrol(&dx, &dy));
}

// ---------------------------------------------------------------------------------------------
// Random rollouts.

struct Tally {
  int steps = 0, bumps = 0, caught = 0, collected = 0, successes = 0, timeouts = 0;
};

void RandomRollouts(const std::string& map_name, int episodes, uint64_t seed, Tally* tally) {
  Params p = Scripted();
  // Distinct rewards, no subset of which sums to another, so no mistake can cancel out.
  p.bump_reward = -3;
  p.collision_reward = -17;
  p.target_reward = 5.5;
  p.exit_reward = 41;
  p.step_reward = -0.125;
  auto w = LoadWorld(map_name, p, seed);
  ASSERT_NE(w, nullptr);
  const GridMap& map = w->map;
  GridWorld& env = *w->env;
  const int n = map.NumTargets();
  const int exit = map.Index(map.exit);
  Rng policy(seed, 0, Stream::kPolicy);

  for (int episode = 0; episode < episodes; ++episode) {
    env.Reset();
    while (!env.Done()) {
      const int action = static_cast<int>(policy.UniformInt(5));
      const int old_robot = env.robot();
      const std::vector<int> old_patrols = env.patrols();
      const uint32_t old_collected = env.collected();
      const StepEvents e = env.Step(action);
      const std::string where =
          map_name + " episode " + std::to_string(episode) + " step " + std::to_string(env.steps());
      ++tally->steps;

      // Positions stay on free cells of the grid.
      ASSERT_GE(env.robot(), 0) << where;
      ASSERT_LT(env.robot(), map.NumCells()) << where;
      ASSERT_TRUE(map.IsFree(map.CellAt(env.robot()))) << where;
      ASSERT_EQ(static_cast<int>(env.patrols().size()), map.NumPatrolmen());
      for (int p : env.patrols()) {
        ASSERT_GE(p, 0) << where;
        ASSERT_LT(p, map.NumCells()) << where;
        ASSERT_TRUE(map.IsFree(map.CellAt(p))) << where;
      }

      // The robot moved as told, or bumped and stayed.
      const Cell from = map.CellAt(old_robot);
      const Cell to{from.x + kActionDx[action], from.y + kActionDy[action]};
      ASSERT_EQ(e.bump, !map.IsFree(to)) << where;
      ASSERT_EQ(env.robot(), e.bump ? old_robot : map.Index(to)) << where;
      // Each patrolman moved at most one cell; caught by any of them.
      bool caught = false;
      for (size_t i = 0; i < old_patrols.size(); ++i) {
        const Cell pf = map.CellAt(old_patrols[i]), pt = map.CellAt(env.patrols()[i]);
        ASSERT_LE(std::abs(pf.x - pt.x) + std::abs(pf.y - pt.y), 1) << where;
        caught |= env.robot() == env.patrols()[i] ||
                  (env.robot() == old_patrols[i] && env.patrols()[i] == old_robot);
      }
      ASSERT_EQ(e.caught, caught) << where;

      const bool moved = env.robot() != old_robot;
      if (e.entered_target >= 0) {
        ASSERT_LT(e.entered_target, n) << where;
        ASSERT_TRUE(moved) << where;
        ASSERT_EQ(map.CellAt(env.robot()), map.targets[e.entered_target]) << where;
        ASSERT_EQ(e.collected, !(old_collected >> e.entered_target & 1u)) << where;
        ASSERT_EQ(env.collected(), old_collected | (1u << e.entered_target)) << where;
      } else {
        ASSERT_FALSE(e.collected) << where;
        ASSERT_EQ(env.collected(), old_collected) << where;
        for (const Cell& t : map.targets) {
          ASSERT_FALSE(moved && map.CellAt(env.robot()) == t) << where;
        }
      }
      ASSERT_EQ(e.entered_exit, moved && env.robot() == exit) << where;
      ASSERT_EQ(e.success, e.entered_exit && env.collected() == env.all_targets()) << where;
      if (e.success) {
        ASSERT_EQ(env.collected(), (1u << n) - 1) << where;
      }
      ASSERT_EQ(e.timeout, !e.success && env.steps() == w->params.max_steps) << where;
      ASSERT_LE(env.steps(), w->params.max_steps) << where;
      ASSERT_EQ(env.Done(), e.Done()) << where;

      // The task reward is the sum the events imply.
      const double expected = p.bump_reward * e.bump + p.collision_reward * e.caught +
                              p.target_reward * e.collected + p.exit_reward * e.success +
                              p.step_reward;
      ASSERT_DOUBLE_EQ(RewardsFor(e, w->params, n).task, expected) << where;

      tally->bumps += e.bump;
      tally->caught += e.caught;
      tally->collected += e.collected;
      tally->successes += e.success;
      tally->timeouts += e.timeout;
    }
  }
}

TEST(GridWorldRolloutTest, Scene2_20x20RandomActions) {
  Tally tally;
  RandomRollouts("scene2_20x20.txt", 200, 2024, &tally);
  // The checks above saw every kind of event.
  EXPECT_GT(tally.bumps, 0);
  EXPECT_GT(tally.caught, 0);
  EXPECT_GT(tally.collected, 0);
  EXPECT_GT(tally.timeouts, 0);
  EXPECT_EQ(tally.successes + tally.timeouts, 200);
}

TEST(GridWorldRolloutTest, Generated64x64WithTwoPatrolmenRandomActions) {
  Tally tally;
  RandomRollouts("gen_64x64_t8_p2.txt", 4, 5, &tally);
  EXPECT_GT(tally.bumps, 0);
  EXPECT_GT(tally.collected, 0);
  EXPECT_EQ(tally.successes + tally.timeouts, 4);
}

TEST(GridWorldRolloutTest, Scene1_10x10RandomActions) {
  Tally tally;
  RandomRollouts("scene1_10x10.txt", 200, 77, &tally);
  EXPECT_GT(tally.bumps, 0);
  EXPECT_GT(tally.caught, 0);
  EXPECT_GT(tally.collected, 0);
  EXPECT_GT(tally.successes, 0);
  EXPECT_EQ(tally.successes + tally.timeouts, 200);
}

}  // namespace
}  // namespace mndq
