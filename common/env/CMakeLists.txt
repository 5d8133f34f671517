# env: the search-and-rescue grid world of the paper's §4 (maps, terrain, the patrolman, step
# events) and the parameters of the task. May use: util.
mndq_cc_library(NAME mndq_env
  SRCS distance_field.cc events.cc grid_world.cc map.cc map_generator.cc params.cc path_search.cc
  terrain.cc
  DEPS mndq_util absl::status absl::statusor absl::strings glog::glog)
