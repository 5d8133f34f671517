#include "learner/checkpoint.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "common/map.h"
#include "common/run_files.h"
#include "common/wire.h"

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

absl::Status Errno(const std::string& what) {
  return absl::InternalError(absl::StrCat(what, ": ", std::strerror(errno)));
}

}  // namespace

absl::Status WriteFileAtomically(const std::string& path, absl::string_view contents) {
  const std::filesystem::path target(path);
  const std::filesystem::path dir = target.has_parent_path() ? target.parent_path() : ".";
  const std::string tmp = (dir / (target.filename().string() + ".tmp")).string();
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Errno(tmp);
  size_t done = 0;
  while (done < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + done, contents.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const absl::Status s = Errno(tmp);
      ::close(fd);
      ::unlink(tmp.c_str());
      return s;
    }
    done += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const absl::Status s = Errno(tmp + " (fsync)");
    ::close(fd);
    ::unlink(tmp.c_str());
    return s;
  }
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const absl::Status s = Errno(path + " (rename)");
    ::unlink(tmp.c_str());
    return s;
  }
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) return Errno(dir.string());
  const int rc = ::fsync(dfd);
  ::close(dfd);
  if (rc != 0) return Errno(dir.string() + " (fsync)");
  return absl::OkStatus();
}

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
