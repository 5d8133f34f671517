"""Learner checkpoints as numpy (docs/python.md): load_checkpoint, and Policy, the greedy (or
ε-greedy) policy of a checkpoint's tables acting in a GridWorld."""
import json
import os

import numpy as np

from . import _mndq
from ._params import check_seed
from .env import GridWorld


class Checkpoint:
    """A checkpoint.pb, read and checked as the C++ tools read it (learner/checkpoint.h).

    tables: "main" (states, layers, actions) — Q_i(S, a), layers the targets in alphabetical
      order then the exit (layout["layer_names"]); a flat variant has one layer and states
      cell·2^targets + collected mask — "risk" (risk states, actions) Q_e(S_e, a),
      "risk_by_behaviour" (risk states, 2, actions) Q_e^j, j patrol or track, and "patrol"
      (patrol states, 2) the learned patrolman's Q_p.
    model: the Dyna model, one row per observed (S, S_e, A): arrays state, risk, action, layer,
      next_cell, next_risk, next_mask, entered_target (-1: none) and the bool events bump,
      caught, collected, exit, success, timeout, approached.
    config: the run's RunConfig as config.json has it; params: its task parameters resolved,
      as GridWorld's keywords; map: its mndq.Map; layout: the tables' sizes.
    """

    def __init__(self, raw):
        self.path = raw["path"]
        self.tables = raw["tables"]
        self.model = raw["model"]
        self.layout = raw["layout"]
        self.config = json.loads(raw["config_json"])
        self.params = raw["params"]
        self.map = raw["map"]
        self.algo = raw["algo"]
        self.table_version = raw["table_version"]
        self.planning_updates = raw["planning_updates"]
        self.transitions_total = raw["transitions_total"]
        self.episodes_total = raw["episodes_total"]
        self.run_id = raw["run_id"]
        self.epoch = raw["epoch"]
        self.written_unix_ns = raw["written_unix_ns"]
        self._config_bytes = raw["config_bytes"]

    @property
    def seed(self):
        return int(self.config["seed"])

    def value_map(self, layer, collected=0):
        """max_a Q(S, a) of one layer (an index or a name of layout["layer_names"]) on the map:
        float (height, width), NaN on obstacles (the paper's Fig. 7). Flat variants: the
        states with the `collected` mask."""
        names = self.layout["layer_names"]
        if isinstance(layer, str):
            if layer not in names:
                raise ValueError(f"layer {layer!r}: this checkpoint's are {names}")
            layer = names.index(layer)
        if not 0 <= layer < len(names):
            raise ValueError(f"layer {layer}: must be in [0, {len(names)})")
        q = self.tables["main"]
        if self.layout["layered"]:
            if collected != 0:
                raise ValueError("collected: only for flat variants (a layered state has no mask)")
            values = q[:, layer, :].max(axis=1)
        else:
            t = self.layout["num_targets"]
            if not 0 <= collected < 1 << t:
                raise ValueError(f"collected={collected}: must be in [0, {1 << t})")
            values = q[collected::1 << t, 0, :].max(axis=1)
        out = values.reshape(self.map.height, self.map.width).astype(float)
        out[self.map.obstacles] = np.nan
        return out

    def make_env(self, render_mode="ansi", **overrides):
        """A GridWorld of the checkpoint's map and parameters whose learned patrolman acts on the
        checkpoint's Q_p, as in the run's evaluation."""
        params = dict(self.params)
        params.update(overrides)
        env = GridWorld(self.map, render_mode=render_mode, **params)
        env.set_patrol_values(self.tables["patrol"])
        return env

    def __repr__(self):
        return (f"<mndq.Checkpoint {self.path}: {self.algo} on {self.config.get('map_path')}, "
                f"table version {self.table_version}, {self.transitions_total} transitions>")


def load_checkpoint(path):
    """Reads a checkpoint.pb (mndq_learner's or mndq_train's); FileNotFoundError for a path that
    is nothing, IsADirectoryError for a folder, CheckpointError (a ValueError) naming the reason
    for a file that is not a checkpoint, truncated, damaged or of another schema."""
    path = os.fspath(path)
    if os.path.isdir(path):
        raise IsADirectoryError(f"{path}: is a folder, not a checkpoint file")
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{path}: no such checkpoint file")
    return Checkpoint(_mndq._load_checkpoint(path))


class Policy:
    """The policy of a checkpoint's algorithm (MNDQ's MNE game, its layers and ε-greedy) over its
    tables, copied when the Policy is made.

    Policy(checkpoint, epsilon=0.0, seed=None): `checkpoint` a Checkpoint or a path. act(obs)
    the action for a GridWorld observation; reset(seed=None) at each episode's start (seed: a
    new stream for the policy's tie-breaks and exploration, else it continues). With
    env.reset(seed=s) and policy.reset(seed=s) for the first episode and reset() for the next,
    the episodes are mndq_eval's of a run with --seed=s.
    """

    def __init__(self, checkpoint, epsilon=0.0, seed=None):
        if not isinstance(checkpoint, Checkpoint):
            checkpoint = load_checkpoint(checkpoint)
        self.checkpoint = checkpoint
        self._core = _mndq._Policy(checkpoint._config_bytes, checkpoint.tables, float(epsilon))
        self._core.reset(check_seed(seed))

    @property
    def epsilon(self):
        return self._core.epsilon

    @epsilon.setter
    def epsilon(self, value):
        self._core.epsilon = float(value)

    @property
    def layer(self):
        """The layer being followed (an index of layout["layer_names"]); -1 before the first
        act() of an episode."""
        return self._core.layer

    def reset(self, seed=None):
        self._core.reset(check_seed(seed))

    def act(self, obs):
        return self._core.act(obs)

    def make_env(self, render_mode="ansi", **overrides):
        return self.checkpoint.make_env(render_mode=render_mode, **overrides)

    def run_episode(self, env, seed=None, render=False):
        """One episode in `env` (reset with `seed`, the policy too when given): a dict of reward,
        steps, collisions, targets, success and, with render, the frames env.render() gave."""
        obs, info = env.reset(seed=seed)
        self.reset(seed)
        frames = [env.render()] if render else None
        total = {"reward": 0.0, "steps": 0, "collisions": 0, "targets": 0, "success": False}
        while True:
            obs, reward, terminated, truncated, info = env.step(self.act(obs))
            total["reward"] += reward
            total["collisions"] += int(info["bump"]) + int(info["caught"])
            if render:
                frames.append(env.render())
            if terminated or truncated:
                break
        total["steps"] = info["steps"]
        total["targets"] = bin(int(obs[3])).count("1")
        total["success"] = bool(terminated)
        if render:
            total["frames"] = frames
        return total

    def evaluate(self, episodes=100, seed=None):
        """Greedy evaluation in C++ (RunSetup::Evaluate, whatever epsilon is): the figures of
        mndq_eval's eval.json for the same seed (default: the run's)."""
        seed = check_seed(seed)
        if isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer)):
            raise TypeError(f"episodes={episodes!r}: must be an int")
        return self._core.evaluate(int(episodes), self.checkpoint.seed if seed is None else seed)
