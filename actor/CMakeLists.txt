mndq_cc_library(NAME mndq_actor_lib
  SRCS actor.cc
  DEPS mndq_common mndq_transport glog::glog absl::time)

add_executable(mndq_actor main.cc)
target_link_libraries(mndq_actor PRIVATE mndq_actor_lib mndq_cli mndq_transport gflags glog::glog)
