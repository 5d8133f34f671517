# agent: MNDQ and its tabular variants (§5): risk states, the layered and risk Q-tables, the
# MNE game, the acting policy, rewards, the Dyna model and learner, one episode. May use:
# util, env.
mndq_cc_library(NAME mndq_agent
  SRCS agent_tables.cc dyna_learner.cc episode.cc model.cc policy.cc rewards.cc
       risk_state.cc variant.cc
  DEPS mndq_env absl::function_ref absl::strings glog::glog)
