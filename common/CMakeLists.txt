# The algorithm with no transport (DESIGN.md §9).
mndq_cc_library(NAME mndq_common
  SRCS
    agent_tables.cc ddpg.cc ddpg_trainer.cc dyna_learner.cc episode.cc episodic_trainer.cc
    events.cc grid_world.cc map.cc mlp.cc model.cc mne.cc params.cc policy.cc rewards.cc
    risk_state.cc run_setup.cc wire.cc terrain.cc trainer.cc variant.cc
  DEPS
    mndq_proto absl::status absl::statusor absl::strings absl::str_format absl::function_ref
    glog::glog Eigen3::Eigen)

# Flag parsing shared by the binaries.
mndq_cc_library(NAME mndq_cli
  SRCS cli.cc signals.cc
  DEPS absl::status absl::strings gflags)

# The files a run writes (config.json, episodes.csv, eval.json, trajectory.csv).
mndq_cc_library(NAME mndq_run_files
  SRCS run_files.cc
  DEPS mndq_common mndq_proto absl::strings absl::str_format)

# Transports: the interface, in-process, and Cyclone DDS.
mndq_cc_library(NAME mndq_transport
  SRCS inproc_transport.cc dds_transport.cc
  DEPS mndq_envelope_idl CycloneDDS::ddsc absl::status absl::statusor absl::strings
       absl::time)
target_compile_definitions(mndq_transport PRIVATE MNDQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The algorithm flags of mndq_train and mndq_learner.
mndq_cc_library(NAME mndq_run_flags
  SRCS run_flags.cc
  DEPS mndq_common mndq_run_files mndq_cli gflags)

# Runs tools/plot.py.
mndq_cc_library(NAME mndq_plot
  SRCS plot.cc
  DEPS absl::status absl::strings)
target_compile_definitions(mndq_plot PRIVATE MNDQ_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
