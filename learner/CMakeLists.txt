mndq_cc_library(NAME mndq_learner_lib
  SRCS learner.cc checkpoint.cc
  DEPS mndq_common mndq_run_files mndq_transport glog::glog absl::time)

add_executable(mndq_learner main.cc)
target_link_libraries(mndq_learner PRIVATE
  mndq_learner_lib mndq_run_flags mndq_run_files mndq_cli mndq_transport gflags glog::glog)
