# gtest binaries, mirroring the source folders. Labels: "slow" marks the statistical
# learning tests (Dyna maze, MNDQ quality), which take longer than the unit tests.
set(COMMON_TESTS map wire terrain grid_world risk_state mne rewards q_table model policy dyna_learner
  trainer mlp ddpg)
foreach(name ${COMMON_TESTS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/common/${name}_test.cc)
    mndq_cc_test(NAME ${name}_test SRCS common/${name}_test.cc DEPS mndq_common mndq_run_files)
  endif()
endforeach()

mndq_cc_test(NAME dyna_maze_test SRCS common/dyna_maze_test.cc DEPS mndq_common LABELS slow)
mndq_cc_test(NAME mndq_quality_test SRCS common/mndq_quality_test.cc DEPS mndq_common LABELS slow)
mndq_cc_test(NAME mndq_train_test SRCS tools/mndq_train_test.cc DEPS mndq_common)
add_dependencies(mndq_train_test mndq_train)
mndq_cc_test(NAME mndq_experiment_test SRCS tools/mndq_experiment_test.cc DEPS mndq_common absl::strings)
add_dependencies(mndq_experiment_test mndq_experiment)
# tools/plot.py's key-step labels overlap neither each other nor the axes' edge.
add_test(NAME plot_labels_test COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/plot_labels_test.py)
set_tests_properties(plot_labels_test PROPERTIES ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)

mndq_cc_test(NAME transport_test SRCS common/transport_test.cc DEPS mndq_transport)
mndq_cc_test(NAME learner_test SRCS learner/learner_test.cc
  DEPS mndq_learner_lib mndq_actor_lib mndq_run_files)
mndq_cc_test(NAME actor_test SRCS actor/actor_test.cc DEPS mndq_actor_lib mndq_run_files)
mndq_cc_test(NAME dds_run_test SRCS learner/dds_run_test.cc
  DEPS mndq_learner_lib mndq_actor_lib mndq_run_files)

# Multi-process: deploy/launch.sh with learner and actor processes over DDS, kill -9, stop.sh.
add_test(NAME launch_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/launch_test.sh)
set_tests_properties(launch_test PROPERTIES TIMEOUT 120 LABELS "multiprocess"
  DEPENDS "mndq_train_test")
mndq_cc_test(NAME distributed_quality_test SRCS learner/distributed_quality_test.cc
  DEPS mndq_learner_lib mndq_actor_lib mndq_run_files LABELS slow SERIAL)
mndq_cc_test(NAME checkpoint_test SRCS learner/checkpoint_test.cc
  DEPS mndq_learner_lib mndq_actor_lib mndq_run_files)
mndq_cc_test(NAME checkpoint_tools_test SRCS tools/checkpoint_tools_test.cc
  DEPS mndq_learner_lib mndq_run_files)
add_dependencies(checkpoint_tools_test mndq_learner mndq_eval)
# Multi-process: kill -9 of an actor and of the learner, resume from the checkpoint.
add_test(NAME crash_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/crash_test.sh)
set_tests_properties(crash_test PROPERTIES TIMEOUT 180 LABELS "multiprocess" RUN_SERIAL TRUE)
mndq_cc_test(NAME loss_accounting_test SRCS learner/loss_accounting_test.cc
  DEPS mndq_learner_lib mndq_actor_lib mndq_run_files SERIAL)
# DDS Security: launch.sh --secure trains; no credentials, a foreign CA, an actor identity
# publishing tables all stay out. Own run id and DDS domain: runs beside the others.
add_test(NAME security_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/security_test.sh)
set_tests_properties(security_test PROPERTIES TIMEOUT 120 LABELS "multiprocess"
  DEPENDS "mndq_train_test")
# Several hosts: network namespaces and veth pairs (root and ip netns; skips otherwise).
add_test(NAME netns_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/netns_test.sh)
set_tests_properties(netns_test PROPERTIES TIMEOUT 180 LABELS "multiprocess" RUN_SERIAL TRUE
  SKIP_RETURN_CODE 77)
# The inputs the fuzz targets of tests/fuzz crashed on, refused now (README "Fuzzing and sanitizers").
mndq_cc_test(NAME fuzz_regression_test SRCS fuzz/fuzz_regression_test.cc DEPS mndq_common)
# Multi-process: mndq_inject's every kind on every topic against a learner and an actor.
add_test(NAME inject_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/inject_test.sh)
set_tests_properties(inject_test PROPERTIES TIMEOUT 300 LABELS "multiprocess")
