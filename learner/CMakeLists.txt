# The central learner (DESIGN.md §8): ingest and validation of transitions, direct updates,
# the Dyna model and planning, table broadcasts, stats and checkpoints. May use every folder
# of common/.
mndq_cc_library(NAME mndq_learner_lib
  SRCS learner.cc background_eval.cc checkpoint.cc learner_watch.cc standby.cc
  transition_audit.cc
  DEPS mndq_wire mndq_run mndq_transport glog::glog absl::time)

mndq_cc_library(NAME mndq_learner_flags SRCS learner_flags.cc
  DEPS mndq_learner_lib mndq_cli gflags absl::time)

mndq_cc_binary(NAME mndq_learner INSTALL SRCS main.cc
  DEPS mndq_learner_lib mndq_learner_flags mndq_cli gflags glog::glog)
