// The flags that name a run on the network, --run_id and --dds_domain (the rules:
// common/transport/run_address.h), defined once for every binary that joins a run:
// mndq_learner, mndq_actor, mndq_monitor, mndq_inject, and mndq_train (--dds_domain only).
// Each binary says in its --help what it does with the run (SetFlagHelp, common/cli/cli.h).
//
// The two flags are defined in two files, run_address_flags.cc (--run_id) and
// dds_domain_flag.cc (--dds_domain): a binary links a file of a static library only when it
// uses something of it, so a binary that never reads FLAGS_run_id has no --run_id in --help.
#ifndef MNDQ_COMMON_CLI_RUN_ADDRESS_FLAGS_H_
#define MNDQ_COMMON_CLI_RUN_ADDRESS_FLAGS_H_

#include "gflags/gflags.h"

DECLARE_string(run_id);
DECLARE_int32(dds_domain);

namespace mndq {

// Exits through ExitBadInput with ValidateRunId's or ValidateDdsDomain's message unless
// --run_id and --dds_domain are valid (--run_id first).
void ValidateRunAddressFlagsOrExit();

// The same for --dds_domain alone.
void ValidateDdsDomainFlagOrExit();

}  // namespace mndq

#endif  // MNDQ_COMMON_CLI_RUN_ADDRESS_FLAGS_H_
