# An environment actor (DESIGN.md §8): acts in the grid world with the newest table snapshot
# and publishes its transitions. May use every folder of common/.
mndq_cc_library(NAME mndq_actor_lib
  SRCS actor.cc
  DEPS mndq_wire mndq_run mndq_transport glog::glog absl::time)

mndq_cc_binary(NAME mndq_actor INSTALL SRCS main.cc
  DEPS mndq_actor_lib mndq_cli gflags glog::glog)
