add_executable(mndq_train mndq_train.cc)
target_link_libraries(mndq_train PRIVATE mndq_common mndq_run_files mndq_cli gflags glog::glog)
