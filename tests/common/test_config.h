// The run configuration tests use: a map of deploy/maps with the default parameters.
#ifndef MNDQ_TESTS_COMMON_TEST_CONFIG_H_
#define MNDQ_TESTS_COMMON_TEST_CONFIG_H_

#include <string>

#include "common/run/run_files.h"
#include "common/util/files.h"
#include "gtest/gtest.h"

namespace mndq {

inline proto::RunConfig TestConfig(const std::string& map_name = "scene2_10x10.txt",
                                   uint64_t seed = 1, int episodes = 10) {
  const std::string path = std::string(MNDQ_SOURCE_DIR "/deploy/maps/") + map_name;
  absl::StatusOr<std::string> text = ReadFile(path);
  EXPECT_TRUE(text.ok()) << text.status();
  absl::StatusOr<GridMap> map = ParseMap(*text, path);
  EXPECT_TRUE(map.ok()) << map.status();
  return MakeRunConfig("mndq", seed, episodes, 10, path, *text, ResolveParams(Params{}, *map));
}

}  // namespace mndq

#endif  // MNDQ_TESTS_COMMON_TEST_CONFIG_H_
