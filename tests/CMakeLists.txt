# gtest binaries, mirroring the source folders: tests/common/<folder>/ tests common/<folder>/.
# Labels: "slow" marks the statistical learning tests (Dyna maze, MNDQ quality), which take
# longer than the unit tests; "multiprocess" the scripts that start processes.
mndq_cc_test(NAME files_test SRCS common/util/files_test.cc DEPS mndq_util)
mndq_cc_test(NAME worker_pool_test SRCS common/util/worker_pool_test.cc DEPS mndq_util)
mndq_cc_test(NAME memory_test SRCS common/util/memory_test.cc DEPS mndq_util)
mndq_cc_test(NAME map_test SRCS common/env/map_test.cc DEPS mndq_env)
mndq_cc_test(NAME map_generator_test SRCS common/env/map_generator_test.cc DEPS mndq_env)
mndq_cc_test(NAME terrain_test SRCS common/env/terrain_test.cc DEPS mndq_env)
# One definition per parameter: proto, flags, validation and docs agree with params.h.
mndq_cc_test(NAME params_test SRCS common/env/params_test.cc DEPS mndq_cli)
mndq_cc_test(NAME grid_world_test SRCS common/env/grid_world_test.cc DEPS mndq_agent)  # rewards match events
foreach(name risk_state mne rewards model policy dyna_learner q_table)
  mndq_cc_test(NAME ${name}_test SRCS common/agent/${name}_test.cc DEPS mndq_agent)
endforeach()
mndq_cc_test(NAME dyna_maze_test SRCS common/agent/dyna_maze_test.cc DEPS mndq_run LABELS slow)
mndq_cc_test(NAME mndq_quality_test SRCS common/agent/mndq_quality_test.cc DEPS mndq_run
  LABELS slow)
mndq_cc_test(NAME mlp_test SRCS common/ddpg/mlp_test.cc DEPS mndq_ddpg)
mndq_cc_test(NAME ddpg_test SRCS common/ddpg/ddpg_test.cc DEPS mndq_run)
mndq_cc_test(NAME trainer_test SRCS common/run/tabular_trainer_test.cc DEPS mndq_run)
mndq_cc_test(NAME run_folder_test SRCS common/run/run_folder_test.cc DEPS mndq_run)
mndq_cc_test(NAME cli_test SRCS common/cli/cli_test.cc DEPS mndq_cli)  # exit codes, shared flags
mndq_cc_test(NAME wire_test SRCS common/wire/wire_test.cc DEPS mndq_wire)
mndq_cc_test(NAME table_delta_test SRCS common/wire/table_delta_test.cc DEPS mndq_wire)
mndq_cc_test(NAME delta_chain_test SRCS common/wire/delta_chain_test.cc DEPS mndq_wire)
mndq_cc_test(NAME drop_reason_test SRCS common/wire/drop_reason_test.cc DEPS mndq_wire)
mndq_cc_test(NAME mndq_train_test SRCS tools/mndq_train_test.cc DEPS mndq_run)
add_dependencies(mndq_train_test mndq_train)
mndq_cc_test(NAME mndq_experiment_test SRCS tools/mndq_experiment_test.cc DEPS mndq_run absl::strings)
add_dependencies(mndq_experiment_test mndq_experiment)
mndq_cc_test(NAME mndq_mapgen_test SRCS tools/mndq_mapgen_test.cc DEPS mndq_env)
mndq_cc_test(NAME monitor_view_test SRCS tools/monitor_view_test.cc DEPS mndq_monitor_view)
mndq_cc_test(NAME dashboard_state_test SRCS tools/dashboard_state_test.cc DEPS mndq_dashboard_state)
add_dependencies(mndq_mapgen_test mndq_mapgen)
# Every .h and .cc formatted as .clang-format says.
add_test(NAME format_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/format_test.sh)
# tools/check_layering.py passes on the tree and fails on a broken include.
add_test(NAME check_layering_test COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_layering_test.py)
set_tests_properties(check_layering_test PROPERTIES ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)
# tools/plot.py's key-step labels overlap neither each other nor the axes' edge.
add_test(NAME plot_labels_test COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/plot_labels_test.py)
set_tests_properties(plot_labels_test PROPERTIES ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)

mndq_cc_test(NAME transport_test SRCS common/transport/transport_test.cc DEPS mndq_transport)
mndq_cc_test(NAME run_address_test SRCS common/transport/run_address_test.cc DEPS mndq_transport)
mndq_cc_test(NAME learner_test SRCS learner/learner_test.cc
  DEPS mndq_learner_lib mndq_actor_lib)
mndq_cc_test(NAME background_eval_test SRCS learner/background_eval_test.cc
  DEPS mndq_learner_lib mndq_actor_lib)
# Issue 11, item 1: what a sender can make the learner keep is bounded; stats.csv end to end.
mndq_cc_test(NAME learner_limits_test SRCS learner/learner_limits_test.cc
  DEPS mndq_learner_lib mndq_actor_lib)
add_dependencies(learner_limits_test mndq_learner)
# A standby follows the active learner's deltas (learner/standby.cc).
mndq_cc_test(NAME standby_follow_test SRCS learner/standby_follow_test.cc
  DEPS mndq_learner_lib mndq_actor_lib)
mndq_cc_test(NAME learner_watch_test SRCS learner/learner_watch_test.cc DEPS mndq_learner_lib)
mndq_cc_test(NAME actor_test SRCS actor/actor_test.cc DEPS mndq_actor_lib)
# Transitions and episode records checked against the learner's own map (issue 11, item 2).
mndq_cc_test(NAME transition_audit_test SRCS learner/transition_audit_test.cc
  DEPS mndq_learner_lib mndq_actor_lib)
mndq_cc_test(NAME dds_run_test SRCS learner/dds_run_test.cc
  DEPS mndq_learner_lib mndq_actor_lib)

# Multi-process: deploy/launch.sh with learner and actor processes over DDS, kill -9, stop.sh.
add_test(NAME launch_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/launch_test.sh)
set_tests_properties(launch_test PROPERTIES TIMEOUT 120 LABELS "multiprocess"
  DEPENDS "mndq_train_test")
mndq_cc_test(NAME distributed_quality_test SRCS learner/distributed_quality_test.cc
  DEPS mndq_learner_lib mndq_actor_lib LABELS slow SERIAL)
mndq_cc_test(NAME checkpoint_test SRCS learner/checkpoint_test.cc
  DEPS mndq_learner_lib mndq_actor_lib)
mndq_cc_test(NAME checkpoint_tools_test SRCS tools/checkpoint_tools_test.cc
  DEPS mndq_learner_lib)
add_dependencies(checkpoint_tools_test mndq_learner mndq_eval)
# Multi-process: kill -9 of an actor and of the learner, resume from the checkpoint.
add_test(NAME crash_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/crash_test.sh)
set_tests_properties(crash_test PROPERTIES TIMEOUT 180 LABELS "multiprocess" RUN_SERIAL TRUE)
add_test(NAME resume_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/resume_test.sh)
set_tests_properties(resume_test PROPERTIES TIMEOUT 180 LABELS "multiprocess" RUN_SERIAL TRUE)
add_test(NAME supervise_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/supervise_test.sh)
set_tests_properties(supervise_test PROPERTIES TIMEOUT 180 LABELS "multiprocess" RUN_SERIAL TRUE)
add_test(NAME standby_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/standby_test.sh)
set_tests_properties(standby_test PROPERTIES TIMEOUT 180 LABELS "multiprocess" RUN_SERIAL TRUE)
mndq_cc_test(NAME loss_accounting_test SRCS learner/loss_accounting_test.cc
  DEPS mndq_learner_lib mndq_actor_lib SERIAL)
# DDS Security: launch.sh --secure trains; no credentials, a foreign CA, an actor identity
# publishing tables all stay out. Own run id and DDS domain: runs beside the others.
add_test(NAME security_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/security_test.sh)
set_tests_properties(security_test PROPERTIES TIMEOUT 120 LABELS "multiprocess"
  DEPENDS "mndq_train_test")
# Several hosts: network namespaces and veth pairs (root and ip netns; skips otherwise).
add_test(NAME netns_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/netns_test.sh)
set_tests_properties(netns_test PROPERTIES TIMEOUT 180 LABELS "multiprocess" RUN_SERIAL TRUE
  SKIP_RETURN_CODE 77)
# Two learners never both active across network partitions (issue 12): namespaces as hosts.
add_test(NAME standby_netns_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/standby_netns_test.sh)
set_tests_properties(standby_netns_test PROPERTIES TIMEOUT 180 LABELS "multiprocess" RUN_SERIAL TRUE
  SKIP_RETURN_CODE 77)
# The soak with a standby, 60 s (issue 12, item 5): actor kills, the active learner killed every
# 20 s and restarted as the standby; nothing lost, no stall above the lease plus 1 s.
add_test(NAME soak_test COMMAND bash ${CMAKE_SOURCE_DIR}/tools/soak.sh --seconds=60 --learner_kill_s=20 --check)
set_tests_properties(soak_test PROPERTIES TIMEOUT 150 LABELS "multiprocess" RUN_SERIAL TRUE)
# tools/time_to_quality.sh on scene2_10x10 (set-ups single and 1): a row per set-up with its
# seconds in the CSV, the plot, exit 2 on a bad flag, nothing left running after SIGTERM.
add_test(NAME time_to_quality_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/time_to_quality_test.sh)
set_tests_properties(time_to_quality_test PROPERTIES TIMEOUT 180 LABELS "multiprocess" RUN_SERIAL TRUE)
# The inputs the fuzz targets of tests/fuzz crashed on, refused now (docs/testing.md "Fuzzing and sanitizers").
mndq_cc_test(NAME fuzz_regression_test SRCS fuzz/fuzz_regression_test.cc DEPS mndq_wire)
# Multi-process: mndq_inject's every kind on every topic against a learner and an actor.
add_test(NAME inject_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/inject_test.sh)
set_tests_properties(inject_test PROPERTIES TIMEOUT 300 LABELS "multiprocess")
# Multi-process: mndq_monitor on a live run: a mistyped run id, --list, a learner killed (said
# silent, waited for) and a new one followed.
add_test(NAME monitor_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/monitor_test.sh)
set_tests_properties(monitor_test PROPERTIES TIMEOUT 120 LABELS "multiprocess")
# Multi-process: mndq_dashboard on a live run in headless Chromium (its figures against
# mndq_monitor --json, its charts and map drawn, the learner killed and resumed) and scraped by
# a real Prometheus server.
add_test(NAME dashboard_test COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/deploy/dashboard_test.py)
set_tests_properties(dashboard_test PROPERTIES TIMEOUT 240 LABELS "multiprocess" RUN_SERIAL TRUE)
# Multi-process: the attacks of issue 11 against a learner and two actors, with their throughput.
add_test(NAME attack_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy/attack_test.sh)
set_tests_properties(attack_test PROPERTIES TIMEOUT 400 LABELS "multiprocess" RUN_SERIAL TRUE)
# The install and the .deb (issue 10): cmake --install into a temporary prefix and cpack -G DEB;
# the installed and the packaged binaries, with the source and build trees hidden, find their
# maps, plot.py and Cyclone configuration; a learner and an actor train over DDS. Needs the
# programs built (ctest after the build); "multiprocess": not in the sanitizer stages.
add_test(NAME install_test
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${CMAKE_BINARY_DIR})
set_tests_properties(install_test PROPERTIES TIMEOUT 120 LABELS "install;multiprocess")
# The Python module mndq (python/, docs/python.md) under pytest: the Gymnasium API, VectorEnv's
# auto-reset and released GIL, checkpoints and policies against mndq_eval, read_run, and the
# C++ world step for step against tools/pure_grid_world.py. Not in the sanitizer builds (no
# module there: python/CMakeLists.txt).
if(NOT MNDQ_SANITIZE)
  add_test(NAME python_test
    COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_test PROPERTIES TIMEOUT 300 ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;MNDQ_BINARY_DIR=${CMAKE_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1")
endif()
