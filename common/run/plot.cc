#include "common/run/plot.h"

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>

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
  const std::string command = absl::StrCat("/usr/bin/python3 '", script.string(), "' ", what, " '",
                                           run_dir, "' > /dev/null");
  const int status = std::system(command.c_str());
  if (status != 0) {
    return absl::UnavailableError(absl::StrCat(
        "plotting failed (", command, "); is python3-matplotlib installed (deploy/setup.sh)?"));
  }
  return absl::OkStatus();
}

}  // namespace mndq
