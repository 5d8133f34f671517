// --dds_domain, apart from --run_id: see run_address_flags.h.
#include "absl/status/status.h"
#include "common/cli/cli.h"
#include "common/cli/run_address_flags.h"
#include "common/transport/run_address.h"

DEFINE_int32(dds_domain, 0, "DDS domain id (0 to 230)");

namespace mndq {

void ValidateDdsDomainFlagOrExit() {
  if (absl::Status s = ValidateDdsDomain(FLAGS_dds_domain); !s.ok()) ExitBadInput(s);
}

}  // namespace mndq
