// Inputs the fuzz targets (tests/fuzz/*_fuzzer.cc) crashed on, kept as files in
// tests/fuzz/regressions/<target>/ in the targets' own input format, fed again to the code
// that crashed: each must now be refused with a message that names the problem. Runs in the
// normal build and, under ASan+UBSan, in build-asan/ (deploy/test.sh).
#include <string>

#include "common/run/run_setup.h"
#include "common/util/files.h"
#include "common/wire/wire.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace mndq {
namespace {

using testing::HasSubstr;

// A wire_fuzzer input of the config topic: one topic byte (0), then the RunConfig payload.
proto::RunConfig WireConfig(const std::string& name) {
  absl::StatusOr<std::string> input =
      ReadFile(MNDQ_SOURCE_DIR "/tests/fuzz/regressions/wire_fuzzer/" + name);
  EXPECT_TRUE(input.ok()) << input.status();
  proto::RunConfig config;
  EXPECT_EQ(input->at(0), 0) << name << " is not a config-topic input";
  EXPECT_TRUE(config.ParseFromString(input->substr(1))) << name;
  // What an actor does with it: dropped as out of range.
  DropReason reason = DropReason::kDecode;
  proto::RunConfig decoded;
  EXPECT_FALSE(DecodeConfig(input->substr(1), &decoded, &reason)) << name;
  EXPECT_EQ(reason, DropReason::kRange) << name;
  return config;
}

struct RefusedConfig {
  const char* file;
  const char* message;
};

class WireFuzzRegressionTest : public testing::TestWithParam<RefusedConfig> {};

TEST_P(WireFuzzRegressionTest, TheConfigIsRefusedNamingTheParameter) {
  const auto setup = RunSetup::FromConfig(WireConfig(GetParam().file));
  ASSERT_FALSE(setup.ok());
  EXPECT_THAT(std::string(setup.status().message()), HasSubstr(GetParam().message));
}

INSTANTIATE_TEST_SUITE_P(
    Crashes, WireFuzzRegressionTest,
    testing::Values(
        // UBSan: signed overflow in RiskStates' (2·d_max+1)², then a multi-GB allocation.
        RefusedConfig{"config_sensing_range_100000", "--sensing_range=100000: must be in [0, 128]"},
        // UBSan: 1e300 converted to int (the terrain's sight radius, the default d_max).
        RefusedConfig{"config_observation_radius_1e300",
                      "--observation_radius=1e+300: must be a number in [0, 128]"}));

}  // namespace
}  // namespace mndq
