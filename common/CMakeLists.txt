# The library code every binary is built from, one folder and one CMake target per concern
# (docs/design.md "Layout"). Dependencies point one way; tools/check_layering.py fails the
# build when an #include breaks it:
#
#   util ← env ← agent ─┐
#              ← ddpg ──┴ run ← cli
#   util ← transport ─────────┴ wire (run + transport)
#
# The algorithm (util, env, agent, ddpg) includes no transport, wire, run, cli, learner or
# actor code.
add_subdirectory(util)
add_subdirectory(env)
add_subdirectory(agent)
add_subdirectory(ddpg)
add_subdirectory(run)
add_subdirectory(transport)
add_subdirectory(wire)
add_subdirectory(cli)
