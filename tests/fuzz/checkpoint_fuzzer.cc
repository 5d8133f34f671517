// libFuzzer target: the checkpoint loader, as `mndq_learner --resume` and `mndq_eval` use it:
// DecodeCheckpointFile (learner/checkpoint.h), then Learner::Resume, which checks the contents
// against the checkpoint's own configuration, then a new checkpoint of the resumed learner,
// which must load again. Every input is tried twice: as the file it is, and with its header's
// length and checksum made to fit what follows the first 28 bytes, so that mutations reach
// the protobuf payload and the checks behind it instead of stopping at the checksum.
#include <cstddef>
#include <cstdint>
#include <string>

#include "absl/strings/string_view.h"
#include "common/transport/inproc_transport.h"
#include "common/util/files.h"
#include "glog/logging.h"
#include "learner/checkpoint.h"
#include "learner/learner.h"
#include "tests/fuzz/fuzz_run.h"

namespace mndq {
namespace {

constexpr size_t kHeaderBytes = 28;  // magic, format, length, checksum

void Load(absl::string_view bytes) {
  absl::StatusOr<proto::Checkpoint> c = DecodeCheckpointFile(bytes, "fuzz/checkpoint.pb");
  if (!c.ok()) return;
  InprocBus bus;
  InprocTransport transport(&bus, c->run_id());
  LearnerOptions options;
  options.run_id = c->run_id();
  absl::StatusOr<std::unique_ptr<Learner>> learner = Learner::Resume(*c, &transport, options);
  if (!learner.ok()) return;
  const std::string again = EncodeCheckpointFile((*learner)->MakeCheckpoint());
  absl::StatusOr<proto::Checkpoint> reloaded = DecodeCheckpointFile(again, "again");
  CHECK(reloaded.ok()) << reloaded.status();
  (*learner)->MakeStats(absl::Now());
}

}  // namespace
}  // namespace mndq

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  mndq::QuietLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const absl::string_view file(reinterpret_cast<const char*>(data), size);
  mndq::Load(file);
  if (size >= mndq::kHeaderBytes) {
    mndq::proto::Checkpoint empty;
    std::string repaired = mndq::EncodeCheckpointFile(empty).substr(0, 12);
    const absl::string_view payload = file.substr(mndq::kHeaderBytes);
    for (uint64_t v : {uint64_t{payload.size()}, mndq::Fnv1a64(payload)}) {
      for (int i = 0; i < 8; ++i) repaired.push_back(static_cast<char>(v >> (8 * i)));
    }
    repaired.append(payload.data(), payload.size());
    mndq::Load(repaired);
  }
  return 0;
}
