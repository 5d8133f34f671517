mndq_cc_library(NAME mndq_learner_lib
  SRCS learner.cc
  DEPS mndq_common mndq_transport glog::glog absl::time)
