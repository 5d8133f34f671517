#include "common/run/plot.h"

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "common/util/data_files.h"

namespace mndq {

absl::Status RunPlot(const std::string& what, const std::string& run_dir) {
  absl::StatusOr<std::filesystem::path> found = FindDataFile("plot.py");
  if (!found.ok()) return found.status();
  const std::filesystem::path& script = *found;
  // The run folder goes through the shell quoted; a quote in it is refused.
  if (run_dir.find('\'') != std::string::npos) {
    return absl::InvalidArgumentError(absl::StrCat(run_dir, ": a quote in the folder name"));
  }
  const std::string command =
      absl::StrCat("/usr/bin/python3 '", script.string(), "' ", what, " '", run_dir, "'");
  // Its stderr is the answer; its stdout is dropped.
  FILE* pipe = popen((command + " 2>&1 > /dev/null").c_str(), "r");
  if (pipe == nullptr) return absl::UnavailableError(absl::StrCat("cannot run ", command));
  std::string said;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, pipe)) said.append(buf, n);
  const int status = pclose(pipe);
  if (status == 0) return absl::OkStatus();
  said = std::string(absl::StripAsciiWhitespace(said));
  return absl::UnavailableError(
      absl::StrCat(command, " failed", said.empty() ? "" : ": ",
                   // Python's own traceback ends with the error; plot.py's messages are one line.
                   said.substr(said.rfind('\n') == std::string::npos ? 0 : said.rfind('\n') + 1)));
}

}  // namespace mndq
