# The user's programs besides the learner and the actor: training in one process, the paper's
# experiments, evaluation, the live monitor, the hostile-input injector and the benchmarks.
mndq_cc_binary(NAME mndq_train INSTALL SRCS mndq_train.cc
  DEPS mndq_cli mndq_run mndq_transport mndq_learner_lib mndq_learner_flags mndq_actor_lib gflags
  glog::glog)

mndq_cc_binary(NAME mndq_experiment INSTALL SRCS mndq_experiment.cc
  DEPS mndq_cli mndq_run gflags glog::glog)

mndq_cc_library(NAME mndq_dashboard_state SRCS dashboard_state.cc
  DEPS mndq_run mndq_monitor_view absl::strings absl::synchronization absl::time)
mndq_cc_binary(NAME mndq_dashboard INSTALL SRCS mndq_dashboard.cc
  DEPS mndq_dashboard_state mndq_cli mndq_run mndq_wire mndq_transport PkgConfig::HTTPLIB gflags
  glog::glog)
mndq_cc_library(NAME mndq_monitor_view SRCS monitor_view.cc DEPS mndq_wire absl::strings absl::time)
mndq_cc_binary(NAME mndq_monitor INSTALL SRCS mndq_monitor.cc
  DEPS mndq_monitor_view mndq_cli mndq_wire mndq_transport gflags glog::glog)

mndq_cc_binary(NAME mndq_eval INSTALL SRCS mndq_eval.cc
  DEPS mndq_learner_lib mndq_cli mndq_run gflags glog::glog)

mndq_cc_binary(NAME mndq_mapgen INSTALL SRCS mndq_mapgen.cc
  DEPS mndq_cli mndq_env gflags glog::glog)

mndq_cc_binary(NAME mndq_inject INSTALL SRCS mndq_inject.cc
  DEPS mndq_cli mndq_wire mndq_transport gflags glog::glog)

# Benchmarks read the bundled maps through the data folder, as installed binaries do.
mndq_cc_binary(NAME mndq_bench SRCS mndq_bench.cc
  DEPS mndq_run mndq_learner_lib mndq_transport benchmark::benchmark glog::glog)
