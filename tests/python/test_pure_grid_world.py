"""The C++ GridWorld (the binding mndq.GridWorld) and tools/pure_grid_world.py play the same rules.

For several maps (with no patrolman, one at the exit, several), both patrolman modes, the
learned patrolman's table given as zeros and as nonzero values with ties, and other parameters,
both worlds are reset with the same seed and stepped with the same actions (random over every
action, bumps into walls and off the map included, and mostly along shortest paths so that
targets and the exit are reached too); every step's obs, reward, terminated, truncated and info
(events, positions, the patrolman's decision) must be equal. After an episode ends, both are
reset without a seed: the random streams continue and must stay equal.

Run with /usr/bin/python3 -m pytest; `mndq` comes from PYTHONPATH (ctest sets it). Without it
the test fails: it does not skip.
"""
import os
import random
import sys

import numpy as np
import pytest

import mndq  # the C++ binding; an ImportError here fails the test

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "tools"))
import pure_grid_world as pure  # noqa: E402

MAPS = os.path.join(ROOT, "deploy", "maps")

# A small crowded map: four patrolmen among walls, so catches, swaps and tracking are common.
CROWD_MAP = """\
; four patrolmen, three targets, a corridor
R..#....b
.#.#.##..
.#...P#.P
.####.#..
a..P..#.E
.##.#...#
...P#c...
"""

# name, keyword arguments of both constructors
CONFIGS = [
    ("learned", {}),
    ("scripted", {"patrolman": "scripted"}),
    ("learned_greedy", {"patrolman": "learned", "patrol_epsilon": 0.0}),
    ("scripted_other_params", {"patrolman": "scripted", "observation_radius": 3.5,
                               "sensing_range": 6, "theta_bins": 7, "p_track": 0.5,
                               "step_reward": -0.1, "target_reward": 2.5, "exit_reward": 3.25,
                               "max_steps": 150}),
    ("learned_no_stay", {"observation_radius": 8.0, "sensing_range": 2, "theta_bins": 1,
                         "stay_action": False, "patrol_epsilon": 0.3, "bump_reward": -1.5,
                         "collision_reward": -7.25}),
]

SEEDS = [1, 7, 2**40 + 3]  # one above 2^32: both halves of the seed feed the stream
STEPS = 1500  # per seed, over as many episodes as fit


@pytest.fixture(scope="module")
def map_paths(tmp_path_factory):
    crowd = tmp_path_factory.mktemp("maps") / "crowd.txt"
    crowd.write_text(CROWD_MAP)
    return {
        "scene2_20x20": os.path.join(MAPS, "scene2_20x20.txt"),  # no P: one patrolman at E
        "scene1_10x10": os.path.join(MAPS, "scene1_10x10.txt"),
        "gen_48x48_t6_p2": os.path.join(MAPS, "gen_48x48_t6_p2.txt"),  # two patrolmen
        "dyna_maze": os.path.join(MAPS, "dyna_maze.txt"),  # no targets, no patrolman
        "crowd": str(crowd),
    }


def patrol_value_count(observation_radius):
    """Q_p's size: (1 + (2·floor(r_o) + 1)²) states × 2 behaviours (common/env/patrolman.h)."""
    r = int(observation_radius)
    return (1 + (2 * r + 1) ** 2) * 2


def plain(value):
    """Sequences as tuples, recursively, so that a list and a tuple of equal items compare
    equal: the test is about the rules, not the container types."""
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return tuple(plain(v) for v in value)
    return value


def assert_same(where, cpp, py):
    """One reset's (obs, info) or one step's (obs, reward, terminated, truncated, info)."""
    cpp_obs, py_obs = cpp[0], py[0]
    assert py_obs.dtype == np.int32 and py_obs.shape == (8,)
    assert np.asarray(cpp_obs).shape == (8,), where
    assert np.array_equal(np.asarray(cpp_obs), py_obs), f"{where}: obs {cpp_obs} != {py_obs}"
    for i, name in ((1, "reward"), (2, "terminated"), (3, "truncated")):
        if len(cpp) > 2:
            assert cpp[i] == py[i], f"{where}: {name} {cpp[i]} != {py[i]}"
    cpp_info, py_info = plain(cpp[-1]), plain(py[-1])
    assert set(cpp_info) == set(py_info), f"{where}: info keys"
    for key in py_info:
        assert cpp_info[key] == py_info[key], (
            f"{where}: info[{key!r}] {cpp_info[key]!r} != {py_info[key]!r}")


class Guide:
    """Actions: mostly one step along a shortest path to the next uncollected target (then the
    exit), from the observation alone; else uniform over every action. Both worlds get the
    same ones, so who computes them does not matter: the pure module's fields do."""

    def __init__(self, map_path, num_actions, seed, guided):
        self.map = pure.load_map_file(map_path)
        terrain = pure.Terrain(self.map, 0)
        exit_cell = self.map.index(self.map.exit)
        self.fields = terrain.targets + [pure.DistanceField(self.map, [exit_cell],
                                                            terrain.neighbours)]
        self.num_actions = num_actions
        self.rng = random.Random(seed)
        self.guided = guided

    def action(self, obs):
        if not self.guided or self.rng.random() < 0.4:
            return self.rng.randrange(self.num_actions)
        cell, mask = int(obs[0]), int(obs[3])
        targets = len(self.map.targets)
        goal = next((t for t in range(targets) if not mask >> t & 1), targets)  # targets: exit
        to = self.fields[goal].step_toward(cell)
        w = self.map.width
        for a in range(4):
            x, y = cell % w + pure.ACTION_DX[a], cell // w + pure.ACTION_DY[a]
            if self.map.in_bounds(x, y) and y * w + x == to:
                return a
        return self.rng.randrange(self.num_actions)


def play_both(map_path, kwargs, q, seed, steps, guided):
    """Steps both worlds side by side; returns how many steps and episodes were compared."""
    cpp_env = mndq.GridWorld(map_path, **kwargs)
    py_env = pure.PureGridWorld(map_path, **kwargs)
    if q is not None:
        cpp_env.set_patrol_values(q)
        py_env.set_patrol_values(q)
    num_actions = 5 if kwargs.get("stay_action", True) else 4
    guide = Guide(map_path, num_actions, seed * 31 + guided, guided)
    where = f"{os.path.basename(map_path)} {kwargs} seed {seed}"

    cpp, py = cpp_env.reset(seed=seed), py_env.reset(seed=seed)
    assert_same(f"{where} reset", cpp, py)
    episodes = 1
    for step in range(steps):
        action = guide.action(py[0])
        cpp, py = cpp_env.step(action), py_env.step(action)
        assert_same(f"{where} step {step} action {action}", cpp, py)
        if py[2] or py[3]:  # the episode ended: the next goes on with the same streams
            cpp, py = cpp_env.reset(), py_env.reset()
            assert_same(f"{where} reset after step {step}", cpp, py)
            episodes += 1
    return steps, episodes


@pytest.mark.parametrize("map_name", ["scene2_20x20", "scene1_10x10", "gen_48x48_t6_p2",
                                      "dyna_maze", "crowd"])
@pytest.mark.parametrize("config_name,kwargs", CONFIGS, ids=[c[0] for c in CONFIGS])
@pytest.mark.parametrize("guided", [False, True], ids=["random", "guided"])
def test_same_episodes(map_paths, map_name, config_name, kwargs, guided):
    del config_name  # only the test id
    for seed in SEEDS:
        play_both(map_paths[map_name], kwargs, None, seed, STEPS, guided)


@pytest.mark.parametrize("map_name", ["scene2_20x20", "gen_48x48_t6_p2", "crowd"])
@pytest.mark.parametrize("patrol_epsilon", [0.0, 0.1])
def test_same_episodes_with_patrol_values(map_paths, map_name, patrol_epsilon):
    """The learned patrolman on a nonzero table: small whole numbers, so that many states tie
    (a random draw) and the others are decided by the values."""
    kwargs = {"patrolman": "learned", "patrol_epsilon": patrol_epsilon}
    rng = random.Random(f"{map_name} {patrol_epsilon}")
    q = [float(rng.randrange(-2, 3)) for _ in range(patrol_value_count(5.0))]
    for seed in SEEDS:
        for guided in (False, True):
            play_both(map_paths[map_name], kwargs, q, seed, STEPS, guided)


def test_patrol_values_of_another_size_are_refused(map_paths):
    with pytest.raises(ValueError):
        pure.PureGridWorld(map_paths["crowd"]).set_patrol_values([0.0] * 3)


def test_step_after_the_end_raises(map_paths):
    kwargs = {"max_steps": 3}
    for env in (mndq.GridWorld(map_paths["crowd"], **kwargs),
                pure.PureGridWorld(map_paths["crowd"], **kwargs)):
        env.reset(seed=1)
        for _ in range(3):
            result = env.step(pure.STAY)
        assert result[3], "max_steps reached: truncated"
        with pytest.raises(RuntimeError):
            env.step(pure.STAY)


def test_a_bad_map_names_where(tmp_path):
    bad = tmp_path / "bad.txt"
    bad.write_text("R..\n.#?\n..E\n")
    with pytest.raises(ValueError, match=r"bad\.txt:2:3: unknown character '\?'"):
        pure.PureGridWorld(str(bad))
