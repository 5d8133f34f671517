// Where a binary finds the files it ships with (the Cyclone DDS configurations, the maps,
// tools/plot.py): <the binary's folder>/../share/mndq, in the build tree (build/bin and
// build/share/mndq, links into the source tree) and wherever `cmake --install` or the .deb put
// them. Nothing of the source tree is compiled in, so a build can be installed and moved.
#ifndef MNDQ_COMMON_UTIL_DATA_FILES_H_
#define MNDQ_COMMON_UTIL_DATA_FILES_H_

#include <filesystem>
#include <string>

#include "absl/status/statusor.h"

namespace mndq {

// <folder of /proc/self/exe>/../share/mndq (empty if the executable cannot be read).
std::filesystem::path DataDir();

// DataDir()/relative if it exists; otherwise NotFound naming where it looked.
absl::StatusOr<std::filesystem::path> FindDataFile(const std::string& relative);

// A map as the user named it: `path` itself if it exists, else the bundled map of that file
// name (DataDir()/maps/<file name>) if there is one, else `path` (whose error names it). So an
// installed `mndq_train --map=scene2_20x20.txt` and the default deploy/maps/... work from any
// folder.
std::string ResolveMapPath(const std::string& path);

}  // namespace mndq

#endif  // MNDQ_COMMON_UTIL_DATA_FILES_H_
