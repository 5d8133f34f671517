// Command-line parsing for the project's binaries, over gflags. gflags itself exits with
// status 1 on a bad flag; the project's rule is a message naming the flag and status 2, so
// each argument is set through gflags' SetCommandLineOption, which reports instead of exiting.
#ifndef MNDQ_COMMON_CLI_CLI_H_
#define MNDQ_COMMON_CLI_CLI_H_

#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "common/env/map.h"

namespace mndq {

// Exit status for bad input: a flag, a map, a config or a checkpoint.
inline constexpr int kExitBadInput = 2;
// Exit status for a failure that is not the input's: a file that cannot be written, DDS.
inline constexpr int kExitFailure = 1;

// Parses argv into the defined gflags. --help prints the project's flags (not glog's) and
// exits 0; any error prints "<program>: <message>" and exits 2.
void ParseFlagsOrExit(int argc, char** argv, const std::string& usage);

// Says what --help tells of `flag` in this binary instead of the text it was defined with: for
// a flag several binaries share (common/cli/run_address_flags.h) whose use differs between
// them. Call before ParseFlagsOrExit.
void SetFlagHelp(absl::string_view flag, absl::string_view help);

// Prints "<program>: <message>" to stderr and exits with kExitBadInput.
[[noreturn]] void ExitBadInput(const absl::Status& status);

// Unless `status` is ok, prints "<program>: <what>: <message>" ("<program>: <message>" when
// `what` is empty) to stderr and exits with kExitFailure.
void ExitOnError(const absl::Status& status, absl::string_view what = "");

// Creates the folder `--<flag>=<dir>` names, and its parents; when it cannot, exits through
// ExitBadInput with "--<flag>=<dir>: cannot create folder: <why>".
void CreateFolderOrExit(absl::string_view flag, const std::string& dir);

// Prints "map <what it holds>" (DescribeMap: size, targets, patrolmen, obstacles, start, exit)
// to stderr: every tool that loads a map says what it parsed, so that a typo shows (any
// letter a-z in a row is a target).
void PrintMapLine(const GridMap& map);

// Unless `ok`, exits through ExitBadInput with "--<flag>=<value>: <rule>".
template <typename T>
void RequireFlag(bool ok, absl::string_view flag, const T& value, absl::string_view rule) {
  if (!ok)
    ExitBadInput(absl::InvalidArgumentError(absl::StrCat("--", flag, "=", value, ": ", rule)));
}

}  // namespace mndq

#endif  // MNDQ_COMMON_CLI_CLI_H_
