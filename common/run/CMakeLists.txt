# run: one run of an algorithm in one process and what it leaves behind: the run setup every
# process builds from a RunConfig, the trainers (tabular, DDPG), greedy evaluation, the run
# files, plotting, and the conversions to and from proto/mndq.proto. May use: util, env,
# agent, ddpg, proto.
mndq_cc_library(NAME mndq_run
  SRCS ddpg_trainer.cc plot.cc proto_convert.cc run_files.cc run_folder.cc run_setup.cc
       tabular_trainer.cc trainer.cc
  DEPS mndq_agent mndq_ddpg mndq_proto absl::function_ref absl::strings absl::str_format
       glog::glog)
