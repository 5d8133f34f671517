#include "common/transport/run_address.h"

#include "gtest/gtest.h"

namespace mndq {
namespace {

TEST(ActorPartitionTest, NamesTheActorOfTheRunAndReadsBack) {
  EXPECT_EQ(ActorPartition("demo", 3), "demo.actor-3");
  EXPECT_EQ(AnyActorPartition("demo"), "demo.actor-*");
  EXPECT_EQ(ActorOfPartition("demo", "demo.actor-3"), std::optional<uint32_t>(3));
  EXPECT_EQ(ActorOfPartition("demo", "demo.actor-0"), std::optional<uint32_t>(0));
  EXPECT_EQ(ActorOfPartition("demo", ActorPartition("demo", 4294967294u)),
            std::optional<uint32_t>(4294967294u));
  // A run id that itself holds the infix: the id is what follows the run's own prefix.
  EXPECT_EQ(ActorOfPartition("x.actor-1", "x.actor-1.actor-2"), std::optional<uint32_t>(2));
}

TEST(ActorPartitionTest, RefusesEveryOtherForm) {
  for (const char* p : {"demo", "demo.actor-", "demo.actor-*", "demo.actor-?", "demo.actor-01",
                        "demo.actor--1", "demo.actor-+1", "demo.actor-1x", "demo.actor-1 ",
                        "demo.actor-4294967295", "demo.actor-4294967296", "demo.actor-99999999999",
                        "other.actor-1", "demo2.actor-1", "*", "demo.*", "demo.actor-1.actor-2"}) {
    EXPECT_EQ(ActorOfPartition("demo", p), std::nullopt) << p;
  }
}

}  // namespace
}  // namespace mndq
