// LearnerWatch (issue 11, item 4): who counts as another learner of the run.
#include "learner/learner_watch.h"

#include <atomic>

#include "common/transport/inproc_transport.h"
#include "gtest/gtest.h"
#include "tests/common/test_config.h"

namespace mndq {
namespace {

class LearnerWatchTest : public testing::Test {
 protected:
  LearnerWatchTest() : self_(&bus_, "run"), other_(&bus_, "run") {
    watch_ = std::move(*LearnerWatch::Create(&self_, "run"));
  }
  // Publishes `payload` as the learner from `t`; the writer stays while the test runs.
  void Publish(Transport& t, const std::string& payload, const std::string& run = "run") {
    writers_.push_back(std::move(*t.CreateWriter(Topic::kConfig)));
    ASSERT_TRUE(writers_.back()->Write({run, kLearnerSender, 1, payload}, absl::Seconds(1)).ok());
  }

  InprocBus bus_;
  InprocTransport self_, other_;
  std::unique_ptr<LearnerWatch> watch_;
  std::vector<std::unique_ptr<Writer>> writers_;
};

TEST_F(LearnerWatchTest, AnotherProcessPublishingTheRunsConfigurationIsALearner) {
  Publish(other_, TestConfig().SerializeAsString());
  EXPECT_EQ(watch_->Others(), std::vector<uint64_t>{other_.origin()});
  // Gone (its writer closed): no longer counted.
  writers_.clear();
  EXPECT_TRUE(watch_->Others().empty());
}

TEST_F(LearnerWatchTest, ItsOwnConfigurationIsNotAnother) {
  Publish(self_, TestConfig().SerializeAsString());
  EXPECT_TRUE(watch_->Others().empty());
}

// Garbage, another run's configuration, or a sender that is not the learner's: nobody is a
// learner, and a learner may start (WaitForOther returns 0 at once after its wait).
TEST_F(LearnerWatchTest, WhatNoLearnerWouldPublishDoesNotCount) {
  InprocTransport third(&bus_, "run"), fourth(&bus_, "run");
  // Each looked at before the next (a keyed topic keeps only the newest sample of a sender).
  Publish(other_, "not a configuration");
  EXPECT_TRUE(watch_->Others().empty());
  Publish(third, TestConfig().SerializeAsString(), "another-run");
  EXPECT_TRUE(watch_->Others().empty());
  writers_.push_back(std::move(*fourth.CreateWriter(Topic::kConfig)));
  ASSERT_TRUE(writers_.back()
                  ->Write({"run", 3, 1, TestConfig().SerializeAsString()}, absl::Seconds(1))
                  .ok());
  EXPECT_TRUE(watch_->Others().empty());
  const std::atomic<bool> stop{false};
  EXPECT_EQ(watch_->WaitForOther(absl::Milliseconds(100), absl::Seconds(5), stop), 0u);
}

}  // namespace
}  // namespace mndq
