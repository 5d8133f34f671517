# cli: what the binaries share: flag parsing with exit code 2 on bad input, the algorithm
# flags and the RunConfig they make, the run address flags (--run_id, --dds_domain). May use:
# util, env, agent, run, transport, gflags.
mndq_cc_library(NAME mndq_cli
  SRCS cli.cc dds_domain_flag.cc run_address_flags.cc run_flags.cc
  DEPS mndq_run mndq_transport gflags absl::status absl::strings)
