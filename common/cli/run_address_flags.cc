#include "common/cli/run_address_flags.h"

#include "absl/status/status.h"
#include "common/cli/cli.h"
#include "common/transport/run_address.h"

// Every binary replaces this text with what it does with the run (SetFlagHelp).
DEFINE_string(run_id, "", "the run: its DDS partition");

namespace mndq {

void ValidateRunAddressFlagsOrExit() {
  if (absl::Status s = ValidateRunId(FLAGS_run_id); !s.ok()) ExitBadInput(s);
  ValidateDdsDomainFlagOrExit();
}

}  // namespace mndq
