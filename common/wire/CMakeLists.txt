# wire: the payload codecs of the distributed system with their validation (proto/README.md)
# and the drop reasons receivers count. May use: util, env, agent, run, transport.
mndq_cc_library(NAME mndq_wire
  SRCS wire.cc table_delta.cc delta_chain.cc drop_reason.cc
  DEPS mndq_run mndq_transport mndq_proto absl::strings absl::function_ref)
