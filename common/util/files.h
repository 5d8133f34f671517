// Whole-file reads and writes, and the hash that names a map's text: the general file helpers
// every layer above uses (maps, run files, checkpoints). Errors name the path.
#ifndef MNDQ_COMMON_UTIL_FILES_H_
#define MNDQ_COMMON_UTIL_FILES_H_

#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace mndq {

// Reads a whole file (error names the path; a folder is refused).
absl::StatusOr<std::string> ReadFile(const std::string& path);

// Writes `contents` to `path`, truncating it.
absl::Status WriteTextFile(const std::string& path, absl::string_view contents);

// Writes `contents` to path.tmp, fsyncs it, renames it over `path` and fsyncs the folder: a
// crash leaves either the old file or the new one, never a torn one (checkpoints).
absl::Status WriteFileAtomically(const std::string& path, absl::string_view contents);

// FNV-1a 64 of the bytes, and as 16 hex digits.
uint64_t Fnv1a64(absl::string_view bytes);
std::string HashHex(absl::string_view bytes);

}  // namespace mndq

#endif  // MNDQ_COMMON_UTIL_FILES_H_
