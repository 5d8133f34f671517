// The fixed run the wire and checkpoint fuzz targets and their seed maker share: scene2_10x10,
// default parameters, mndq, run id "fuzz". Payloads of the transitions and tables topics are
// checked against this run's layout, as a learner or an actor of it would.
#ifndef MNDQ_TESTS_FUZZ_FUZZ_RUN_H_
#define MNDQ_TESTS_FUZZ_FUZZ_RUN_H_

#include <string>

#include "common/env/map.h"
#include "common/env/params.h"
#include "common/run/run_files.h"
#include "common/util/files.h"
#include "glog/logging.h"
#include "google/protobuf/stubs/logging.h"
#include "proto/mndq.pb.h"

namespace mndq {

inline constexpr char kFuzzRunId[] = "fuzz";

inline proto::RunConfig FuzzRunConfig() {
  const std::string path = MNDQ_SOURCE_DIR "/deploy/maps/scene2_10x10.txt";
  absl::StatusOr<std::string> text = ReadFile(path);
  CHECK(text.ok()) << text.status();
  absl::StatusOr<GridMap> map = ParseMap(*text, path);
  CHECK(map.ok()) << map.status();
  return MakeRunConfig("mndq", 1, 20, 10, "deploy/maps/scene2_10x10.txt", *text,
                       ResolveParams(Params{}, *map));
}

// libFuzzer's LLVMFuzzerInitialize of the targets: glog only for errors, protobuf's parse
// complaints (invalid UTF-8 in a string field, …) silenced: rejecting those is the point.
inline void QuietLogs() {
  FLAGS_minloglevel = 2;
  google::protobuf::SetLogHandler(nullptr);
}

// The first byte of a wire fuzz input names the topic; the rest is the payload.
enum class FuzzTopic : uint8_t { kConfig = 0, kTransitions = 1, kTables = 2, kStats = 3 };
inline constexpr int kFuzzTopics = 4;

}  // namespace mndq

#endif  // MNDQ_TESTS_FUZZ_FUZZ_RUN_H_
