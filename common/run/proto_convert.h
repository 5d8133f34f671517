// The project's structs as their proto/mndq.proto messages and back: every ToProto/FromProto
// overload in one place (run files, the wire and checkpoints all use these).
#ifndef MNDQ_COMMON_RUN_PROTO_CONVERT_H_
#define MNDQ_COMMON_RUN_PROTO_CONVERT_H_

#include "common/agent/episode.h"
#include "common/env/params.h"
#include "common/run/run_setup.h"
#include "proto/mndq.pb.h"

namespace mndq {

// Params ⇄ proto.
proto::Params ToProto(const Params& p);
Params FromProto(const proto::Params& p);

// An episode's summary on the wire (and in checkpoints), and back.
void ToProto(const EpisodeSummary& s, proto::EpisodeRecord* r);
EpisodeSummary FromProto(const proto::EpisodeRecord& r);

// A greedy evaluation as eval.json holds it.
proto::EvalSummary ToProto(const EvalResult& eval);

}  // namespace mndq

#endif  // MNDQ_COMMON_RUN_PROTO_CONVERT_H_
