// Runs the project's plotting tool, tools/plot.py (Debian's /usr/bin/python3 with
// python3-matplotlib, installed by deploy/setup.sh), on a run folder.
#ifndef MNDQ_COMMON_RUN_PLOT_H_
#define MNDQ_COMMON_RUN_PLOT_H_

#include <string>

#include "absl/status/status.h"

namespace mndq {

// `what`: plot.py's command ("trajectory", "curves", "risk", "values", "experiment"). The
// error is the command, to run it by hand, and what plot.py said on stderr (its own reason:
// a file with no rows, matplotlib missing).
absl::Status RunPlot(const std::string& what, const std::string& run_dir);

}  // namespace mndq

#endif  // MNDQ_COMMON_RUN_PLOT_H_
