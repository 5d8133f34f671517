#include "common/run/tabular_trainer.h"

#include "common/run/run_files.h"

#include "common/util/files.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace mndq {
namespace {

GridMap Scene(const char* name) {
  absl::StatusOr<GridMap> map = LoadMapFile(std::string(MNDQ_SOURCE_DIR "/deploy/maps/") + name);
  EXPECT_TRUE(map.ok()) << map.status();
  return *map;
}

TEST(TrainerTest, SameSeedSameEpisodesOtherSeedOtherEpisodes) {
  const GridMap map = Scene("scene2_10x10.txt");
  auto a = TabularTrainer::Create(map, Params{}, "mndq", 3);
  auto b = TabularTrainer::Create(map, Params{}, "mndq", 3);
  auto c = TabularTrainer::Create(map, Params{}, "mndq", 4);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  bool differs = false;
  for (int e = 0; e < 20; ++e) {
    const EpisodeSummary sa = (*a)->TrainEpisode(), sb = (*b)->TrainEpisode(),
                         sc = (*c)->TrainEpisode();
    EXPECT_EQ(sa.steps, sb.steps);
    EXPECT_EQ(sa.reward, sb.reward);
    differs |= sa.steps != sc.steps;
  }
  EXPECT_TRUE(differs);
  EXPECT_EQ((*a)->learner().tables().main.values(), (*b)->learner().tables().main.values());
}

TEST(TrainerTest, EvaluationIsGreedyRepeatableAndDoesNotLearn) {
  auto t = TabularTrainer::Create(Scene("scene2_10x10.txt"), Params{}, "mndq", 1);
  ASSERT_TRUE(t.ok());
  for (int e = 0; e < 50; ++e) (*t)->TrainEpisode();
  const std::vector<double> before = (*t)->learner().tables().main.values();
  std::vector<TrajectoryStep> first, second;
  const EvalResult r1 = (*t)->Evaluate(10, &first);
  const EvalResult r2 = (*t)->Evaluate(10, &second);
  EXPECT_EQ(r1.mean_steps, r2.mean_steps);
  EXPECT_EQ(first.size(), second.size());
  EXPECT_EQ((*t)->learner().tables().main.values(), before);
  ASSERT_FALSE(first.empty());
  EXPECT_EQ(first.front().step, 0);
  EXPECT_EQ(static_cast<int>(first.size()) - 1, first.back().step);
}

TEST(TrainerTest, RefusesUnknownAlgorithmsBadParametersAndHugeFlatTables) {
  const GridMap map = Scene("scene2_10x10.txt");
  EXPECT_THAT(TabularTrainer::Create(map, Params{}, "sarsa", 1).status().message(),
              testing::HasSubstr("--algo=sarsa: unknown algorithm"));
  Params bad;
  bad.gamma = 2;
  EXPECT_THAT(TabularTrainer::Create(map, bad, "mndq", 1).status().message(),
              testing::HasSubstr("--gamma=2"));
  std::string text = "R";
  for (char c = 'a'; c <= 'z'; ++c) text.push_back(c);
  text += "E\n";
  const absl::StatusOr<GridMap> many = ParseMap(text, "many.txt");
  ASSERT_TRUE(many.ok()) << many.status();
  EXPECT_TRUE(TabularTrainer::Create(*many, Params{}, "mndq", 1).ok());  // layered: 27 tables
  EXPECT_THAT(TabularTrainer::Create(*many, Params{}, "dynaq", 1).status().message(),
              testing::HasSubstr("many.txt: --algo=dynaq needs a table of"));
}

}  // namespace
}  // namespace mndq

namespace mndq {
namespace {

TEST(RunFilesTest, MapHashIsStandardFnv1a64) {
  // Test vectors of the FNV-1a 64 reference (Fowler, Noll, Vo).
  EXPECT_EQ(HashHex(""), "cbf29ce484222325");
  EXPECT_EQ(HashHex("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(HashHex("foobar"), "85944171f73967e8");
}

}  // namespace
}  // namespace mndq
