// Payload codecs (common/wire.h): what the validation refuses, at the edges of the ranges.
#include "common/wire.h"

#include <limits>
#include <memory>

#include "common/run_setup.h"
#include "gtest/gtest.h"

namespace mndq {
namespace {

std::unique_ptr<RunSetup> RunWithMaxSteps(int max_steps) {
  absl::StatusOr<GridMap> map = ParseMap("R.a\n..E\n", "wire_test");
  EXPECT_TRUE(map.ok()) << map.status();
  Params p;
  p.max_steps = max_steps;
  absl::StatusOr<std::unique_ptr<RunSetup>> setup = RunSetup::Create(*map, p, "mndq");
  EXPECT_TRUE(setup.ok()) << setup.status();
  return std::move(*setup);
}

const char* DecodeEpisode(const RunSetup& setup, int steps, int collisions) {
  EpisodeSummary s;
  s.steps = steps;
  s.collisions = collisions;
  DecodedBatch out;
  const char* reason = nullptr;
  const bool ok = DecodeBatch(EncodeBatch(7, 1, 0, {}, {s}), setup.map(), setup.params(),
                              setup.layout(), &out, &reason);
  return ok ? "ok" : reason;
}

// With --max_steps near INT_MAX, 2·steps overflowed int (UBSan) before the check was made in
// 64 bits; a learner must refuse, not misjudge, an episode with impossible counts.
TEST(DecodeBatchTest, EpisodeCountsNearIntMaxAreCheckedWithoutOverflow) {
  const int kMax = std::numeric_limits<int>::max();
  const std::unique_ptr<RunSetup> setup = RunWithMaxSteps(kMax);
  EXPECT_STREQ(DecodeEpisode(*setup, kMax, kMax), "ok");
  EXPECT_STREQ(DecodeEpisode(*setup, kMax / 2 + 1, kMax), "ok");
  EXPECT_STREQ(DecodeEpisode(*setup, 10, 21), kDropRange);
  EXPECT_STREQ(DecodeEpisode(*setup, 10, 20), "ok");
  EXPECT_STREQ(DecodeEpisode(*setup, 0, 0), kDropRange);
}

}  // namespace
}  // namespace mndq
