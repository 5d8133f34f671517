// The learner's audit of transitions against its own map (learner/transition_audit.h): every
// transition and record of honest GridWorld rollouts passes (random and trained policies,
// several maps and variants, many seeds, batched as an actor batches them), each kind of
// impossible transition and inconsistent record is refused, and the learner, fed honest
// traffic mixed with forged batches, counts only the honest episodes.
#include "learner/transition_audit.h"

#include <atomic>
#include <functional>
#include <optional>
#include <thread>

#include "absl/strings/str_split.h"
#include "actor/actor.h"
#include "common/agent/rewards.h"
#include "common/env/map_generator.h"
#include "common/run/run_files.h"
#include "common/run/tabular_trainer.h"
#include "common/transport/inproc_transport.h"
#include "common/util/files.h"
#include "glog/logging.h"
#include "gtest/gtest.h"
#include "learner/learner.h"
#include "tests/common/test_config.h"

namespace mndq {
namespace {

// A bundled map, or "gen:<width>:<patrolmen>": a generated square map with that many
// patrolmen (several patrolmen crowd a small map: the nearest one seen changes often).
GridMap LoadMap(const std::string& name) {
  if (name.rfind("gen:", 0) == 0) {
    const std::vector<std::string> f = absl::StrSplit(name, ':');
    const int side = std::stoi(f[1]);
    absl::StatusOr<GridMap> map = GenerateMap(
        {.width = side, .height = side, .targets = 3, .patrolmen = std::stoi(f[2]), .seed = 4});
    CHECK(map.ok()) << map.status();
    return *map;
  }
  absl::StatusOr<GridMap> map = LoadMapFile(MNDQ_SOURCE_DIR "/deploy/maps/" + name);
  CHECK(map.ok()) << map.status();
  return *map;
}

std::unique_ptr<RunSetup> MakeSetup(const GridMap& map, const Params& params, const char* algo) {
  absl::StatusOr<std::unique_ptr<RunSetup>> setup = RunSetup::Create(map, params, algo);
  CHECK(setup.ok()) << setup.status();
  return std::move(*setup);
}

// One step of an actor's stream: the transition, and the episode's record after its last step.
struct StreamStep {
  Transition t;
  std::optional<EpisodeSummary> record;
};

std::vector<StreamStep> Rollout(const RunSetup& setup, const AgentTables& tables, uint64_t seed,
                                int episodes, double epsilon) {
  GridWorld env(setup.terrain(), setup.params(), Rng(seed, 0, Stream::kEnvironment));
  Observer observer(setup.variant().risk, setup.risk_states());
  Rng rng(seed, 0, Stream::kPolicy);
  std::vector<StreamStep> steps;
  for (int e = 0; e < episodes; ++e) {
    const EpisodeSummary s = RunEpisode(env, observer, setup.policy(), tables, epsilon, rng,
                                        [&](const Transition& t, const GridWorld&) {
                                          steps.push_back({.t = t, .record = std::nullopt});
                                          return true;
                                        });
    steps.back().record = s;
  }
  return steps;
}

// Batches as an actor makes them: `sizes` transitions each (cycled), every record in the
// batch of its episode's last step; encoded and decoded as on the wire.
std::vector<DecodedBatch> Batches(const RunSetup& setup, const std::vector<StreamStep>& steps,
                                  const std::vector<size_t>& sizes) {
  std::vector<DecodedBatch> out;
  size_t i = 0, k = 0;
  while (i < steps.size()) {
    const size_t end = std::min(steps.size(), i + sizes[k++ % sizes.size()]);
    std::vector<Transition> ts;
    std::vector<EpisodeSummary> records;
    for (; i < end; ++i) {
      ts.push_back(steps[i].t);
      if (steps[i].record) records.push_back(*steps[i].record);
    }
    DecodedBatch b;
    DropReason reason = DropReason::kDecode;
    CHECK(DecodeBatch(EncodeBatch(1, 7, 1, ts, records), setup.map(), setup.params(),
                      setup.layout(), &b, &reason))
        << reason;
    out.push_back(std::move(b));
  }
  return out;
}

struct Coverage {
  int bumps = 0, caught = 0, collected = 0, exits = 0, successes = 0, timeouts = 0, layers = 0;
  int risk_seen = 0;
};

TEST(TransitionAuditTest, HonestRolloutsAllPassAndEveryRecordVerifies) {
  struct Case {
    const char* map;
    const char* algo;
    int max_steps;
    bool stay;
  };
  const Case cases[] = {
      {"scene2_10x10.txt", "mndq", 0, true},
      {"scene2_10x10.txt", "exp2", 120, true},
      {"scene2_10x10.txt", "exp3", 0, true},
      {"scene1_10x10.txt", "mndq", 150, true},
      {"scene2_20x20.txt", "mndq", 0, true},
      {"scene1_20x20.txt", "exp1", 300, true},
      {"dyna_maze.txt", "dynaq", 0, false},
      {"dyna_maze.txt", "mndq", 60, true},
      {"scene2_10x10.txt", "qlearning", 0, false},
      {"gen:12:4", "mndq", 0, true},
      {"gen:16:3", "exp1", 200, true},
      {"gen_64x64_t8_p2.txt", "mndq", 400, true},
  };
  Coverage cov;
  int records = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.map) + " " + c.algo);
    const GridMap map = LoadMap(c.map);
    Params params;
    params.max_steps = c.max_steps;
    params.stay_action = c.stay;
    const std::unique_ptr<RunSetup> setup = MakeSetup(map, params, c.algo);
    auto trainer = TabularTrainer::Create(map, params, c.algo, 3);
    ASSERT_TRUE(trainer.ok()) << trainer.status();
    for (int e = 0; e < 60; ++e) (*trainer)->TrainEpisode();
    const AgentTables zero(setup->layout());
    for (uint64_t seed = 1; seed <= 20; ++seed) {
      // Random actions on zero tables (ties everywhere), then a trained ε-greedy policy.
      const bool trained = seed % 2 == 0;
      const std::vector<StreamStep> steps =
          Rollout(*setup, trained ? (*trainer)->learner().tables() : zero, seed,
                  map.width * map.height > 200 ? 6 : 15, trained ? 0.1 : 1.0);
      TransitionAudit audit(*setup);
      EpisodeTrack track;
      uint64_t seq = 0;
      const std::vector<size_t> sizes = {1, 256, 7, 64, 1, 1, 300, 33};
      int taken = 0;
      for (DecodedBatch& b : Batches(*setup, steps, sizes)) {
        const size_t sent = b.episodes.size();
        const std::optional<DropReason> why = audit.Audit(++seq, &b, &track);
        ASSERT_FALSE(why.has_value())
            << *why << ": " << audit.refusal() << " (seed " << seed << ", batch " << seq << ")";
        EXPECT_EQ(b.episodes.size(), sent) << "every honest record verifies";
        taken += b.episodes.size();
      }
      EXPECT_EQ(audit.episodes_unverified(), 0u);
      records += taken;
      for (const StreamStep& s : steps) {
        const StepEvents& e = s.t.events;
        cov.bumps += e.bump;
        cov.caught += e.caught;
        cov.collected += e.collected;
        cov.exits += e.entered_exit;
        cov.successes += e.success;
        cov.timeouts += e.timeout;
        cov.risk_seen += s.t.risk != 0;
        cov.layers += s.t.layer != 0;
      }
      // The records are exact: the same doubles the audit adds.
      double reward = 0;
      for (const StreamStep& s : steps) {
        reward += RewardsFor(s.t.events, setup->params(), setup->layout().num_targets).task;
        if (s.record) {
          EXPECT_EQ(s.record->reward, reward);
          reward = 0;
        }
      }
    }
  }
  EXPECT_GT(records, 500);
  // Every rule was exercised by honest steps.
  EXPECT_GT(cov.bumps, 0);
  EXPECT_GT(cov.caught, 0);
  EXPECT_GT(cov.collected, 0);
  EXPECT_GT(cov.exits, 0);
  EXPECT_GT(cov.successes, 0);
  EXPECT_GT(cov.timeouts, 0);
  EXPECT_GT(cov.risk_seen, 0);
  EXPECT_GT(cov.layers, 0);
}

// One honest stream, walked one transition per batch; before each honest batch a tampered
// copy of it is offered, which must be refused (the audit's state stays as it was).
class TamperTest : public testing::Test {
 protected:
  using Tamper = std::function<bool(Transition& t, std::vector<EpisodeSummary>& records)>;

  void Load(const char* map_name, const char* algo, uint64_t seed, int max_steps = 0) {
    map_ = LoadMap(map_name);
    Params params;
    params.max_steps = max_steps;
    setup_ = MakeSetup(map_, params, algo);
    auto trainer = TabularTrainer::Create(map_, params, algo, seed);
    CHECK(trainer.ok());
    for (int e = 0; e < 80; ++e) (*trainer)->TrainEpisode();
    // Trained episodes (successes), then random ones (the exit entered too early, bumps).
    steps_ = Rollout(*setup_, (*trainer)->learner().tables(), seed, 12, 0.3);
    const std::vector<StreamStep> random =
        Rollout(*setup_, AgentTables(setup_->layout()), seed + 100, 6, 1.0);
    steps_.insert(steps_.end(), random.begin(), random.end());
  }

  // How many steps `tamper` changed; each must be refused with `why` (and `what`, if given).
  int ExpectAllRefused(const Tamper& tamper, DropReason why, absl::string_view what = {}) {
    TransitionAudit audit(*setup_);
    EpisodeTrack track;
    uint64_t seq = 0;
    int tampered = 0;
    for (const StreamStep& s : steps_) {
      std::vector<EpisodeSummary> records;
      if (s.record) records.push_back(*s.record);
      DecodedBatch forged;
      forged.transitions = {s.t};
      forged.episodes = records;
      if (tamper(forged.transitions[0], forged.episodes)) {
        ++tampered;
        const EpisodeTrack before = track;
        const std::optional<DropReason> got = audit.Audit(seq + 1, &forged, &track);
        EXPECT_EQ(got, why) << "step " << seq + 1 << ": " << audit.refusal();
        if (got && !what.empty()) {
          EXPECT_EQ(audit.refusal(), what) << "step " << seq + 1;
        }
        EXPECT_EQ(track.last_seq, before.last_seq);
      }
      DecodedBatch honest;
      honest.transitions = {s.t};
      honest.episodes = records;
      const std::optional<DropReason> got = audit.Audit(++seq, &honest, &track);
      EXPECT_FALSE(got.has_value()) << "honest step " << seq << ": " << audit.refusal();
      if (got) break;
      EXPECT_EQ(honest.episodes.size(), records.size());
    }
    return tampered;
  }

  // A free cell at least two steps from `cell`, not the robot's start.
  int FarCell(int cell) const {
    for (int c = 0; c < map_.NumCells(); ++c) {
      const Cell a = map_.CellAt(c), b = map_.CellAt(cell);
      if (!map_.obstacle[c] && std::abs(a.x - b.x) + std::abs(a.y - b.y) >= 2 &&
          c != map_.Index(map_.robot_start)) {
        return c;
      }
    }
    return -1;
  }
  uint32_t AllTargets() const { return (uint32_t{1} << map_.NumTargets()) - 1; }

  GridMap map_;
  std::unique_ptr<RunSetup> setup_;
  std::vector<StreamStep> steps_;
};

TEST_F(TamperTest, EachImpossibleTransitionIsRefused) {
  Load("scene2_10x10.txt", "mndq", 4);
  const DropReason kImpossible = DropReason::kImpossible;
  // Teleport: a next cell the action does not reach.
  EXPECT_GT(ExpectAllRefused(
                [&](Transition& t, auto&) {
                  t.next_cell = FarCell(t.cell);
                  return true;
                },
                kImpossible, "a next cell the action does not reach"),
            100);
  // Through a wall (or off the map) without a bump.
  EXPECT_GT(ExpectAllRefused(
                [&](Transition& t, auto&) {
                  if (!t.events.bump) return false;
                  t.events.bump = false;
                  const Cell at = map_.CellAt(t.cell);
                  const Cell beyond{at.x + 2 * kActionDx[t.action], at.y + 2 * kActionDy[t.action]};
                  if (map_.IsFree(beyond)) t.next_cell = map_.Index(beyond);
                  return true;
                },
                kImpossible, "a blocked move without a bump"),
            0);
  // A bump where the move is free.
  EXPECT_GT(ExpectAllRefused(
                [&](Transition& t, auto&) {
                  if (t.events.bump || t.next_cell == t.cell) return false;
                  t.events = {.bump = true};
                  t.next_cell = t.cell;
                  t.next_mask = t.mask;
                  return true;
                },
                kImpossible, "a bump on a free move"),
            100);
  // A target collected off its cell.
  EXPECT_GT(ExpectAllRefused(
                [&](Transition& t, auto&) {
                  if (t.events.entered_target >= 0 || t.mask == AllTargets()) return false;
                  const int i = std::countr_one(t.mask);
                  t.events.entered_target = static_cast<int8_t>(i);
                  t.events.collected = true;
                  t.next_mask |= 1u << i;
                  return true;
                },
                kImpossible, "a target entered off its cell"),
            100);
  // A target collected twice.
  EXPECT_GT(ExpectAllRefused(
                [&](Transition& t, auto&) {
                  if (t.events.entered_target < 0 || t.events.collected) return false;
                  t.events.collected = true;
                  return true;
                },
                kImpossible, "a target collected twice"),
            0);
  // Success without every target (on the exit), and success off the exit.
  EXPECT_GT(ExpectAllRefused(
                [&](Transition& t, auto&) {
                  if (!t.events.entered_exit || t.events.success) return false;
                  t.events.success = true;
                  t.events.timeout = false;
                  return true;
                },
                kImpossible, "success without the exit and every target"),
            0);
  EXPECT_GT(ExpectAllRefused(
                [&](Transition& t, auto&) {
                  if (t.events.entered_exit) return false;
                  t.events.success = true;
                  t.events.timeout = false;
                  return true;
                },
                kImpossible, "success without the exit and every target"),
            100);
  // A mask that loses a bit.
  EXPECT_GT(ExpectAllRefused(
                [&](Transition& t, auto&) {
                  if (t.mask == 0) return false;
                  t.next_mask &= t.mask - 1;  // drops the lowest collected bit
                  return true;
                },
                kImpossible, "a next mask that is not the mask plus the target"),
            100);
  // The attack: stay, and claim every target, the exit and success.
  EXPECT_GT(
      ExpectAllRefused(
          [&](Transition& t, auto&) {
            t.action = kStay;
            t.next_cell = t.cell;
            t.events = {
                .collected = true, .entered_exit = true, .success = true, .entered_target = 0};
            t.next_mask = AllTargets();
            return true;
          },
          kImpossible),
      100);
  // A timeout before max_steps.
  EXPECT_GT(ExpectAllRefused(
                [&](Transition& t, auto&) {
                  if (t.events.Done()) return false;
                  t.events.timeout = true;
                  return true;
                },
                kImpossible, "a timeout not at max_steps"),
            100);
  // The layer of a target already collected.
  EXPECT_GT(ExpectAllRefused(
                [&](Transition& t, auto&) {
                  if (t.mask == 0) return false;
                  t.layer = std::countr_zero(t.mask);
                  return true;
                },
                kImpossible),
            0);
  // A step that does not begin where the last one ended: a stay somewhere else.
  EXPECT_GT(ExpectAllRefused(
                [&](Transition& t, auto&) {
                  const int far = FarCell(t.cell);
                  t = {.cell = far,
                       .mask = t.mask,
                       .risk = 0,
                       .action = kStay,
                       .layer = t.layer,
                       .events = {},
                       .next_cell = far,
                       .next_mask = t.mask,
                       .next_risk = 0};
                  return true;
                },
                kImpossible),
            100);
  // On the patrolman's cell (S'_e at distance 0) without caught, and caught where S'_e says
  // the patrolman is not.
  EXPECT_GT(ExpectAllRefused(
                [&](Transition& t, auto&) {
                  if (!t.events.caught || t.next_risk == 0 ||
                      setup_->risk_states().Distance(t.next_risk) != 0) {
                    return false;
                  }
                  t.events.caught = false;
                  return true;
                },
                kImpossible, "on the patrolman's cell but not caught"),
            0);
  EXPECT_GT(ExpectAllRefused(
                [&](Transition& t, auto&) {
                  if (t.events.caught || t.next_risk != 0) return false;
                  t.events.caught = true;
                  return true;
                },
                kImpossible),
            100);
}

TEST_F(TamperTest, CaughtWithoutAPatrolmanAndRiskStatesThatCannotBeAreRefused) {
  Load("dyna_maze.txt", "mndq", 5, 200);  // no targets, no patrolman
  EXPECT_GT(ExpectAllRefused(
                [&](Transition& t, auto&) {
                  t.events.caught = true;
                  return true;
                },
                DropReason::kImpossible, "caught on a map without a patrolman"),
            100);
  EXPECT_GT(ExpectAllRefused(
                [&](Transition& t, auto&) {
                  t.next_risk = 1;
                  return true;
                },
                DropReason::kImpossible, "a risk state where nothing can be seen"),
            100);
}

// The patrolman's decisions (Q_p's experience) are held to where the robot saw it, and the
// "approached" bit to a patrolman seen before and after the step.
TEST_F(TamperTest, ForgedPatrolmanDecisionsAreRefused) {
  Load("scene2_10x10.txt", "mndq", 6);
  const PatrolStates states(setup_->params().observation_radius);
  // A decision in a step where the patrolman did not see the robot, claimed far off.
  EXPECT_GT(ExpectAllRefused(
                [&](Transition& t, auto&) {
                  if (t.patrol.state != 0 || t.risk != 0) return false;
                  t.patrol = {.state = states.Encode(1, 0), .behaviour = kTrack};
                  return map_.IsFree({t.cell % map_.width - 1, t.cell / map_.width});
                },
                DropReason::kImpossible, "a patrolman's decision where the robot did not see it"),
            20);
  // A real decision moved next to the robot (where the robot would have seen it at distance 1).
  const int next_to = states.Encode(1, 0);
  EXPECT_GT(ExpectAllRefused(
                [&](Transition& t, auto&) {
                  if (t.patrol.state == 0) return false;
                  int dx = 0, dy = 0;
                  states.Decode(t.patrol.state, &dx, &dy);
                  if (std::abs(dx) + std::abs(dy) == 1) return false;
                  t.patrol.state = next_to;
                  return true;
                },
                DropReason::kImpossible),
            5);
  // A next state more than one cell from the state.
  EXPECT_GT(ExpectAllRefused(
                [&](Transition& t, auto&) {
                  if (t.patrol.state == 0 || t.patrol.next_state == 0) return false;
                  int dx = 0, dy = 0;
                  states.Decode(t.patrol.state, &dx, &dy);
                  const int mx = t.next_cell % map_.width - t.cell % map_.width;
                  const int my = t.next_cell / map_.width - t.cell / map_.width;
                  // The same offset from the robot's new cell shifted by 2 more cells.
                  const int nx = dx + mx + (dx + mx > 0 ? -2 : 2), ny = dy + my;
                  if (nx * nx + ny * ny > 25) return false;
                  t.patrol.next_state = states.Encode(nx, ny);
                  return true;
                },
                DropReason::kImpossible),
            5);
  // Approached with the patrolman unseen.
  EXPECT_GT(ExpectAllRefused(
                [&](Transition& t, auto&) {
                  if (t.risk != 0) return false;
                  t.events.approached = true;
                  return true;
                },
                DropReason::kImpossible, "the patrolman seen to come nearer while unseen"),
            20);
}

TEST_F(TamperTest, InconsistentRecordsAreRefused) {
  Load("scene2_10x10.txt", "mndq", 6);
  const DropReason kEpisode = DropReason::kEpisode;
  auto record = [](auto change) {
    return [change](Transition&, std::vector<EpisodeSummary>& records) {
      if (records.empty()) return false;
      change(records[0]);
      return true;
    };
  };
  EXPECT_GT(ExpectAllRefused(record([](EpisodeSummary& r) { ++r.steps; }), kEpisode,
                             "a record with other steps"),
            5);
  EXPECT_GT(ExpectAllRefused(record([](EpisodeSummary& r) { r.steps = 1; }), kEpisode), 5);
  EXPECT_GT(ExpectAllRefused(record([](EpisodeSummary& r) { ++r.collisions; }), kEpisode,
                             "a record with other collisions"),
            5);
  EXPECT_GT(ExpectAllRefused(record([](EpisodeSummary& r) { r.success = !r.success; }), kEpisode,
                             "a record with another success"),
            5);
  EXPECT_GT(ExpectAllRefused(record([](EpisodeSummary& r) { r.reward += 100; }), kEpisode,
                             "a record with another reward"),
            5);
  EXPECT_GT(ExpectAllRefused(record([](EpisodeSummary& r) { r.targets ^= 1; }), kEpisode,
                             "a record with other targets"),
            5);
  // A record with no episode ending in its batch; an episode's end without its record.
  EXPECT_GT(ExpectAllRefused(
                [](Transition& t, std::vector<EpisodeSummary>& records) {
                  if (t.events.Done()) return false;
                  records.push_back({.reward = 100, .steps = 10, .targets = 3, .success = true});
                  return true;
                },
                kEpisode, "a record of no episode that ended in the batch"),
            100);
  EXPECT_GT(ExpectAllRefused(
                [](Transition&, std::vector<EpisodeSummary>& records) {
                  if (records.empty()) return false;
                  records.clear();
                  return true;
                },
                kEpisode, "an episode that ended without its record"),
            5);
}

TEST_F(TamperTest, FakeEpisodeRecordsWithoutTransitionsAreRefused) {
  Load("scene2_10x10.txt", "mndq", 7);
  TransitionAudit audit(*setup_);
  EpisodeTrack track;
  DecodedBatch fake;
  fake.episodes.assign(1000, {.reward = 100, .steps = 20, .targets = 3, .success = true});
  EXPECT_EQ(audit.Audit(1, &fake, &track), DropReason::kEpisode);
  EXPECT_EQ(track.last_seq, 0u);
  // Also after a gap (a learner that does not know where the sender is).
  EXPECT_EQ(audit.Audit(40, &fake, &track), DropReason::kEpisode);
}

TEST_F(TamperTest, AfterAGapOrAResumeRecordsAreCountedUnverifiedUntilAnEpisodeStart) {
  Load("scene2_10x10.txt", "mndq", 8);
  const std::vector<DecodedBatch> batches = Batches(*setup_, steps_, {50});
  int records = 0;
  for (const DecodedBatch& b : batches) records += b.episodes.size();
  ASSERT_GT(records, 4);
  for (const size_t skipped : {size_t{0}, size_t{3}, batches.size() / 2}) {
    SCOPED_TRACE(skipped);
    TransitionAudit audit(*setup_);
    EpisodeTrack track;
    int verified = 0, lost = 0;
    for (size_t i = 0; i < batches.size(); ++i) {
      DecodedBatch b = batches[i];
      if (i == skipped) {  // lost on the way
        lost = b.episodes.size();
        continue;
      }
      ASSERT_FALSE(audit.Audit(i + 1, &b, &track).has_value()) << audit.refusal();
      verified += b.episodes.size();
    }
    // The episode in progress at the gap is not counted; every later one is.
    EXPECT_EQ(audit.episodes_unverified(), 1u);
    EXPECT_EQ(verified + lost + 1, records);
  }
  // A learner resumed mid-stream: the first batch it sees has sequence 57.
  TransitionAudit audit(*setup_);
  EpisodeTrack track;
  int verified = 0;
  for (size_t i = 1; i < batches.size(); ++i) {
    DecodedBatch b = batches[i];
    ASSERT_FALSE(audit.Audit(56 + i, &b, &track).has_value()) << audit.refusal();
    verified += b.episodes.size();
  }
  EXPECT_EQ(audit.episodes_unverified(), 1u);
  EXPECT_EQ(verified + 1 + static_cast<int>(batches[0].episodes.size()), records);
  // Unverifiable records must still agree with what was seen.
  TransitionAudit strict(*setup_);
  EpisodeTrack mid;
  for (size_t i = 1; i < batches.size(); ++i) {
    DecodedBatch b = batches[i];
    if (!b.episodes.empty()) {
      b.episodes[0].success = !b.episodes[0].success;
      EXPECT_EQ(strict.Audit(56 + i, &b, &mid), DropReason::kEpisode);
      break;
    }
    ASSERT_FALSE(strict.Audit(56 + i, &b, &mid).has_value()) << strict.refusal();
  }
}

// ---- The learner: honest traffic with forged batches mixed in.

proto::RunConfig Config(const char* map_name, uint64_t seed) {
  return TestConfig(map_name, seed, 100);
}

// A batch of "stay, and collect every target and succeed" steps at the start, and its record.
std::string StayAndClaimEverything(const RunSetup& setup, uint32_t actor, uint64_t incarnation) {
  const GridMap& map = setup.map();
  const int start = map.Index(map.robot_start);
  const uint32_t all = (uint32_t{1} << map.NumTargets()) - 1;
  std::vector<Transition> ts;
  for (int i = 0; i < 8; ++i) {
    ts.push_back({.cell = start,
                  .mask = i == 0 ? 0 : all,
                  .action = kStay,
                  .layer = 0,
                  .events = {.collected = true,
                             .entered_exit = true,
                             .success = true,
                             .entered_target = static_cast<int8_t>(i % map.NumTargets())},
                  .next_cell = start,
                  .next_mask = all});
  }
  EpisodeSummary s{.reward = 100, .steps = 1, .targets = map.NumTargets(), .success = true};
  return EncodeBatch(actor, incarnation, 1, ts, {s, s, s, s, s, s, s, s});
}

TEST(AuditedLearnerTest, ForgedBatchesAmongHonestOnesAreDroppedAndCountOnlyHonestEpisodes) {
  InprocBus bus;
  InprocTransport transport(&bus, "run");
  LearnerOptions lo;
  lo.run_id = "run";
  lo.max_episodes = 1'000'000;
  lo.stats_window = 1000;
  auto learner = Learner::Create(Config("scene2_10x10.txt", 2), &transport, lo);
  ASSERT_TRUE(learner.ok()) << learner.status();
  Learner& l = **learner;
  const AgentTables zero(l.setup().layout());
  const std::vector<StreamStep> steps = Rollout(l.setup(), zero, 9, 40, 1.0);
  int honest_episodes = 0, honest_successes = 0;
  for (const StreamStep& s : steps) {
    if (s.record) {
      ++honest_episodes;
      honest_successes += s.record->success;
    }
  }
  // Honest batches of 16 transitions from actor 1; every 50th batch (2%) a forged one from
  // actor 2.
  uint64_t seq = 0, forged_seq = 0, forged = 0;
  size_t i = 0;
  while (i < steps.size()) {
    if (seq % 49 == 48) {
      ++forged;
      l.Ingest({"run", 2, ++forged_seq, StayAndClaimEverything(l.setup(), 2, 99)});
    }
    std::vector<Transition> ts;
    std::vector<EpisodeSummary> records;
    for (const size_t end = std::min(steps.size(), i + 16); i < end; ++i) {
      ts.push_back(steps[i].t);
      if (steps[i].record) records.push_back(*steps[i].record);
    }
    l.Ingest({"run", 1, ++seq, EncodeBatch(1, 5, 1, ts, records)});
  }
  ASSERT_GT(forged, 10u);
  EXPECT_EQ(l.dropped().at("impossible"), forged);
  EXPECT_EQ(l.dropped().size(), 1u);
  EXPECT_EQ(l.episodes_total(), static_cast<uint64_t>(honest_episodes));
  EXPECT_EQ(l.transitions_total(), steps.size());
  for (const EpisodeLogRow& row : l.episodes()) EXPECT_EQ(row.actor, 1u);
  const proto::Stats stats = l.MakeStats(absl::Now());
  EXPECT_DOUBLE_EQ(stats.success_rate(), static_cast<double>(honest_successes) / honest_episodes);
  EXPECT_EQ(stats.episodes_unverified(), 0u);
}

TEST(AuditedLearnerTest, FakeEpisodesDoNotEndARunEarly) {
  InprocBus bus;
  InprocTransport learner_side(&bus, "run"), actor_side(&bus, "run"), attacker_side(&bus, "run");
  LearnerOptions lo;
  lo.run_id = "run";
  lo.max_episodes = 30;
  auto learner = Learner::Create(Config("scene2_10x10.txt", 3), &learner_side, lo);
  ASSERT_TRUE(learner.ok()) << learner.status();
  std::atomic<bool> stop{false}, learner_done{false};
  uint64_t actor_episodes = 0, fakes_sent = 0;
  std::thread actor_thread([&] {
    ActorOptions ao;
    ao.run_id = "run";
    ao.actor_id = 0;
    auto actor = Actor::Connect(&actor_side, ao, stop);
    ASSERT_TRUE(actor.ok()) << actor.status();
    ASSERT_TRUE((*actor)->Run(stop).ok());
    actor_episodes = (*actor)->counters().episodes;
  });
  std::thread attacker([&] {
    auto writer = attacker_side.CreateTransitionsWriter(7);
    ASSERT_TRUE(writer.ok());
    const RunSetup& setup = (*learner)->setup();
    // 160 batches, each with 1000 successful episodes and no transitions (and every other
    // one with "stay and claim everything" transitions).
    for (uint64_t seq = 1; seq <= 160 && !learner_done.load(); ++seq) {
      std::string payload;
      if (seq % 2 == 0) {
        payload = StayAndClaimEverything(setup, 7, 123);
      } else {
        std::vector<EpisodeSummary> fake(
            1000, {.reward = 100, .steps = 12, .targets = 3, .success = true});
        payload = EncodeBatch(7, 123, 1, {}, fake);
      }
      if ((*writer)->Write({"run", 7, seq, payload}, absl::Seconds(1)).ok()) ++fakes_sent;
    }
  });
  ASSERT_TRUE((*learner)->Run(stop).ok());
  learner_done = true;
  attacker.join();
  actor_thread.join();
  Learner& l = **learner;
  EXPECT_EQ(l.episodes_total(), 30u);
  ASSERT_EQ(l.episodes().size(), 30u);
  for (const EpisodeLogRow& row : l.episodes()) EXPECT_EQ(row.actor, 0u);
  // The run ended on the actor's 30 episodes, not on the 160,000 forged ones.
  EXPECT_GE(actor_episodes, 30u);
  EXPECT_GT(fakes_sent, 0u);
  uint64_t refused = 0;
  for (const char* reason : {"episode", "impossible"}) {
    if (l.dropped().count(reason)) refused += l.dropped().at(reason);
  }
  EXPECT_GT(refused, 0u);
}

}  // namespace
}  // namespace mndq
