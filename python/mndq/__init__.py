"""mndq from Python (docs/python.md): the search-and-rescue grid world with the Gymnasium API
(GridWorld, and VectorEnv stepped in C++), learner checkpoints and run folders as numpy arrays,
and a checkpoint's policy.

    import mndq
    env = mndq.GridWorld("deploy/maps/scene2_20x20.txt")
    obs, info = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
"""
from ._mndq import ACTION_NAMES, MAX_MAP_CELLS, CheckpointError, Info, Map, load_map, parse_map
from ._params import PARAMETERS
from .checkpoint import Checkpoint, Policy, load_checkpoint
from .env import EVENT_BITS, OBS_FIELDS, GridWorld, VectorEnv, decode_events, render_rgb
from .runs import read_csv, read_run
from .spaces import Box, Discrete, MultiDiscrete

__all__ = [
    "ACTION_NAMES", "MAX_MAP_CELLS", "CheckpointError", "Info", "Map", "load_map", "parse_map",
    "PARAMETERS", "Checkpoint", "Policy", "load_checkpoint", "EVENT_BITS", "OBS_FIELDS",
    "GridWorld", "VectorEnv", "decode_events", "render_rgb", "read_csv", "read_run", "Box",
    "Discrete", "MultiDiscrete",
]
