mndq_cc_library(NAME mndq_actor_lib
  SRCS actor.cc
  DEPS mndq_common mndq_transport glog::glog absl::time)
