add_executable(mndq_train mndq_train.cc)
target_link_libraries(mndq_train PRIVATE
  mndq_common mndq_run_files mndq_run_flags mndq_cli mndq_transport mndq_learner_lib
  mndq_actor_lib mndq_plot gflags glog::glog)

add_executable(mndq_experiment mndq_experiment.cc)
target_compile_options(mndq_experiment PRIVATE -Wall -Wextra)
target_link_libraries(mndq_experiment PRIVATE
  mndq_common mndq_run_files mndq_run_flags mndq_cli mndq_plot gflags glog::glog)

add_executable(mndq_bench mndq_bench.cc)
target_compile_definitions(mndq_bench PRIVATE MNDQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(mndq_bench PRIVATE
  mndq_common mndq_run_files mndq_learner_lib mndq_transport benchmark::benchmark glog::glog)

add_executable(mndq_monitor mndq_monitor.cc)
target_link_libraries(mndq_monitor PRIVATE
  mndq_common mndq_run_files mndq_cli mndq_transport gflags glog::glog)

add_executable(mndq_eval mndq_eval.cc)
target_link_libraries(mndq_eval PRIVATE
  mndq_learner_lib mndq_common mndq_run_files mndq_cli mndq_plot gflags glog::glog)

add_executable(mndq_inject mndq_inject.cc)
target_link_libraries(mndq_inject PRIVATE
  mndq_common mndq_cli mndq_transport gflags glog::glog)
