# ddpg: the DDPG baseline's networks and learner (DESIGN.md §7). May use: util, env.
mndq_cc_library(NAME mndq_ddpg
  SRCS ddpg.cc mlp.cc
  DEPS mndq_env glog::glog Eigen3::Eigen)
