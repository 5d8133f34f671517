#include "learner/checkpoint.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "common/env/map.h"
#include "common/run/run_files.h"
#include "common/util/files.h"
#include "common/wire/wire.h"

namespace mndq {
namespace {

constexpr char kMagic[] = "MNDQCKPT";
constexpr size_t kHeader = 8 + 4 + 8 + 8;

void PutLe(std::string* out, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out->push_back(static_cast<char>(v >> (8 * i)));
}

uint64_t GetLe(absl::string_view in, size_t at, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= uint64_t{static_cast<unsigned char>(in[at + i])} << (8 * i);
  return v;
}

}  // namespace

std::string EncodeCheckpointFile(const proto::Checkpoint& checkpoint) {
  const std::string payload = checkpoint.SerializeAsString();
  std::string out(kMagic, 8);
  PutLe(&out, kCheckpointFormat, 4);
  PutLe(&out, payload.size(), 8);
  PutLe(&out, Fnv1a64(payload), 8);
  out += payload;
  return out;
}

absl::StatusOr<proto::Checkpoint> DecodeCheckpointFile(absl::string_view bytes,
                                                       const std::string& path) {
  auto refuse = [&path](absl::string_view why) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", why));
  };
  if (bytes.size() < 8 || bytes.substr(0, 8) != absl::string_view(kMagic, 8)) {
    return refuse("not an MNDQ checkpoint (no MNDQCKPT header)");
  }
  if (bytes.size() < kHeader) return refuse("truncated checkpoint (header cut short)");
  const uint64_t format = GetLe(bytes, 8, 4);
  if (format != kCheckpointFormat) {
    return refuse(absl::StrCat("checkpoint format ", format, ", this build reads ", kCheckpointFormat));
  }
  const uint64_t length = GetLe(bytes, 12, 8);
  if (bytes.size() - kHeader < length) {
    return refuse(absl::StrCat("truncated checkpoint: ", bytes.size() - kHeader, " of ", length,
                               " payload bytes"));
  }
  if (bytes.size() - kHeader > length) return refuse("checkpoint has bytes after its payload");
  const absl::string_view payload = bytes.substr(kHeader);
  if (Fnv1a64(payload) != GetLe(bytes, 20, 8)) {
    return refuse("checkpoint checksum mismatch: the file is damaged");
  }
  proto::Checkpoint c;
  if (!c.ParseFromArray(payload.data(), static_cast<int>(payload.size()))) {
    return refuse("checkpoint payload does not parse");
  }
  if (c.schema() != kWireSchema) {
    return refuse(absl::StrCat("checkpoint schema ", c.schema(), ", this build reads ", kWireSchema));
  }
  return c;
}

absl::StatusOr<proto::Checkpoint> ReadCheckpointFile(const std::string& path) {
  absl::StatusOr<std::string> bytes = ReadFile(path);
  if (!bytes.ok()) return bytes.status();
  return DecodeCheckpointFile(*bytes, path);
}

}  // namespace mndq
