"""The grid world with the Gymnasium API (docs/python.md): GridWorld, and VectorEnv, N worlds
stepped in C++ with numpy arrays in and out.

Both are the C++ environment of the training runs (common/env/grid_world.h), not a copy:
reset(seed=s) seeds it as mndq_eval seeds its evaluation of a run with --seed=s, so the same
seed and actions give the same episode.
"""
import os

import numpy as np

from . import _mndq
from ._params import check_names, check_seed
from .spaces import Box, Discrete, MultiDiscrete

OBS_FIELDS = _mndq.OBS_FIELDS

# VectorEnv's info["events"] bits (decode_events turns them into bool arrays).
EVENT_BITS = {"bump": 1, "caught": 2, "collected": 4, "exit": 8, "approached": 16}

# render(mode="rgb_array") colours: free, obstacle, target, collected target, exit, robot,
# patrolman, robot caught.
_COLOURS = {
    "free": (245, 245, 240), "obstacle": (60, 60, 60), "target": (240, 160, 30),
    "collected": (200, 225, 200), "exit": (40, 170, 80), "robot": (30, 90, 220),
    "patrol": (210, 40, 40), "caught": (150, 0, 150),
}


def _as_map(map):
    if isinstance(map, _mndq.Map):
        return map
    if isinstance(map, (str, os.PathLike)):
        path = os.fspath(map)
        if not os.path.isfile(path):
            raise FileNotFoundError(f"{path}: no such map file")
        return _mndq.load_map(path)
    raise TypeError(f"map: a path or an mndq.Map (load_map, parse_map), not {type(map).__name__}")


def _spaces(core):
    """The observation space of a world: the bounds of each field of OBS_FIELDS."""
    m = core.map
    p = core.params
    reach = p["sensing_range"]
    low = [0, 0, 0, 0, 0, 0, -reach, -reach]
    high = [m.width * m.height - 1, m.width - 1, m.height - 1, (1 << len(m.targets)) - 1,
            core.num_risk_states - 1, 1, reach, reach]
    n = 5 if p["stay_action"] else 4
    return Discrete(n), Box(low, high, dtype=np.int32, names=OBS_FIELDS)


class _Env:
    """What both environments have of Gymnasium's Env besides reset and step."""

    def close(self):
        pass

    @property
    def unwrapped(self):
        return self

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


class GridWorld(_Env, _mndq._GridWorld):
    """The search-and-rescue grid world (paper §4), one episode at a time.

    GridWorld(map, render_mode="ansi", **params): `map` a map file or an mndq.Map; `params`
    any task parameters of mndq.PARAMETERS (observation_radius=5, patrolman="learned", ...).

    reset(seed=None, options=None) -> (obs, info);
    step(action) -> (obs, reward, terminated, truncated, info).
    obs: int32[8], the fields of mndq.OBS_FIELDS: the robot's cell (y·W + x), x, y, the
    collected targets (bit i: target i in alphabetical order), the risk state S_e, whether it
    senses a patrolman (seen) and its offset dx, dy (patrolman − robot; 0 when not seen).
    terminated: success (exit reached with every target); truncated: max_steps reached.
    info: the step's events (bump, caught, collected, exit, success, timeout, approached,
    target: the letter entered or None), steps, and for analysis only the full state
    (info["state"]: robot, patrols, collected, patrol_decision).
    """

    metadata = {"render_modes": ["ansi", "rgb_array"], "render_fps": 4}

    def __init__(self, map, render_mode="ansi", **params):
        check_names("GridWorld", params)
        if render_mode not in (None, "ansi", "rgb_array"):
            raise ValueError(f"render_mode={render_mode!r}: must be 'ansi' or 'rgb_array'")
        super().__init__(_as_map(map), params)
        self.render_mode = render_mode
        self.action_space, self.observation_space = _spaces(self)
        self.spec = None

    def reset(self, seed=None, options=None):
        return super().reset(check_seed(seed))

    def render(self):
        """None without a render_mode (Gymnasium's rule); the world as text (render_mode "ansi": `#` obstacle, letters the targets not yet
        collected, E exit, R robot, P patrolman, X both on one cell) or as an RGB array
        (height·cell_px, width·cell_px, 3) uint8 (render_mode "rgb_array", 8 pixels a cell)."""
        if self.render_mode is None:
            return None
        robot, patrols, collected = self._state()
        if self.render_mode == "rgb_array":
            return render_rgb(self.map, robot, patrols, collected)
        return self.map.render(robot, patrols, collected)


def render_rgb(map, robot, patrols, collected, cell_px=8):
    """An RGB picture of a world state: uint8 (H·cell_px, W·cell_px, 3)."""
    img = np.empty((map.height, map.width, 3), dtype=np.uint8)
    img[:] = _COLOURS["free"]
    img[map.obstacles] = _COLOURS["obstacle"]
    for i, (x, y) in enumerate(map.targets):
        img[y, x] = _COLOURS["collected" if collected >> i & 1 else "target"]
    ex, ey = map.exit
    img[ey, ex] = _COLOURS["exit"]
    for x, y in patrols:
        img[y, x] = _COLOURS["patrol"]
    rx, ry = robot
    img[ry, rx] = _COLOURS["caught"] if tuple(robot) in {tuple(p) for p in patrols} else \
        _COLOURS["robot"]
    return np.repeat(np.repeat(img, cell_px, axis=0), cell_px, axis=1)


class VectorEnv(_Env, _mndq._VectorEnv):
    """num_envs grid worlds of one map stepped together in C++, the GIL released while they step.

    VectorEnv(map, num_envs, **params); reset(seed=None) -> (obs, info) with obs int32
    (num_envs, 8); step(actions) -> (obs, reward, terminated, truncated, info), arrays of
    num_envs. Sub-environment i is seeded as GridWorld.reset(seed=seed + i).

    Auto-reset as EnvPool's (Gymnasium's "next_step"): a sub-environment whose episode ended in
    a step is reset by the next step, which ignores its action and returns its first
    observation, reward 0, terminated and truncated False, info["steps"] 0.
    info: "events" uint8 (bits EVENT_BITS; decode_events makes bool arrays of them), "target"
    int8 (index of the target cell entered, -1: none), "steps" int32.
    """

    metadata = {"autoreset_mode": "next_step", "render_modes": []}

    def __init__(self, map, num_envs, **params):
        check_names("VectorEnv", params)
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)):
            raise TypeError(f"num_envs={num_envs!r}: must be an int")
        super().__init__(_as_map(map), int(num_envs), params)
        self.single_action_space, self.single_observation_space = _spaces(self)
        self.action_space = MultiDiscrete([self.single_action_space.n] * self.num_envs)
        self.observation_space = Box(
            np.broadcast_to(self.single_observation_space.low, (self.num_envs, 8)),
            np.broadcast_to(self.single_observation_space.high, (self.num_envs, 8)),
            dtype=np.int32, names=OBS_FIELDS)
        self.spec = None

    def reset(self, seed=None, options=None):
        return super().reset(check_seed(seed))


def decode_events(events):
    """VectorEnv's info["events"] as a dict of bool arrays (bump, caught, collected, exit,
    approached)."""
    events = np.asarray(events)
    return {name: (events & bit) != 0 for name, bit in EVENT_BITS.items()}
