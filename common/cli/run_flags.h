// The algorithm flags shared by mndq_train and mndq_learner (every parameter of Table 1 and
// DESIGN.md §1, the map, the algorithm, the seed), and the RunConfig they make.
#ifndef MNDQ_COMMON_CLI_RUN_FLAGS_H_
#define MNDQ_COMMON_CLI_RUN_FLAGS_H_

#include "common/env/params.h"
#include "gflags/gflags.h"
#include "proto/mndq.pb.h"

DECLARE_string(map);
DECLARE_string(algo);
DECLARE_uint64(seed);
DECLARE_int32(eval_episodes);
DECLARE_string(patrolman);

namespace mndq {

// Exits with code 2 on a --patrolman that is neither learned nor scripted.
Params ParamsFromFlags();

// Reads --map and checks every algorithm flag; on bad input prints a message naming the flag
// or file and exits with code 2. `episodes` is recorded in the configuration.
proto::RunConfig RunConfigFromFlagsOrExit(int episodes);

}  // namespace mndq

#endif  // MNDQ_COMMON_CLI_RUN_FLAGS_H_
