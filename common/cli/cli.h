// Command-line parsing for the project's binaries, over gflags. gflags itself exits with
// status 1 on a bad flag; the project's rule is a message naming the flag and status 2, so
// each argument is set through gflags' SetCommandLineOption, which reports instead of exiting.
#ifndef MNDQ_COMMON_CLI_CLI_H_
#define MNDQ_COMMON_CLI_CLI_H_

#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"

namespace mndq {

// Exit status for bad input: a flag, a map, a config or a checkpoint.
inline constexpr int kExitBadInput = 2;

// Parses argv into the defined gflags. --help prints the project's flags (not glog's) and
// exits 0; any error prints "<program>: <message>" and exits 2.
void ParseFlagsOrExit(int argc, char** argv, const std::string& usage);

// Prints "<program>: <message>" to stderr and exits with kExitBadInput.
[[noreturn]] void ExitBadInput(const absl::Status& status);

// Unless `ok`, exits through ExitBadInput with "--<flag>=<value>: <rule>".
template <typename T>
void RequireFlag(bool ok, absl::string_view flag, const T& value, absl::string_view rule) {
  if (!ok) ExitBadInput(absl::InvalidArgumentError(absl::StrCat("--", flag, "=", value, ": ", rule)));
}

}  // namespace mndq

#endif  // MNDQ_COMMON_CLI_CLI_H_
