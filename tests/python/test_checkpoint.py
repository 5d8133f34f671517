"""mndq.load_checkpoint and mndq.Policy against the C++ tools' reading of the same file."""
import csv
import json
import os

import numpy as np
import pytest

import mndq
from conftest import map_path


def checkpoint_of(trained):
    return os.path.join(trained[0], "checkpoint.pb")


def test_the_tables_model_and_configuration(trained):
    c = mndq.load_checkpoint(checkpoint_of(trained))
    layout = c.layout
    m = c.map
    assert (m.width, m.height) == (10, 10) and layout["layered"]
    assert layout["layer_names"] == list(m.target_letters) + ["exit"]
    assert c.tables["main"].shape == (m.width * m.height, len(m.targets) + 1, 5)
    assert c.tables["risk"].shape == (layout["num_risk_states"], 5)
    assert c.tables["risk_by_behaviour"].shape == (layout["num_risk_states"], 2, 5)
    assert c.tables["patrol"].shape == (layout["num_patrol_states"], 2)
    assert np.any(c.tables["main"] != 0) and np.all(np.isfinite(c.tables["main"]))
    assert c.config["algo"] == "mndq" and c.seed == 3 and c.algo == "mndq"
    assert c.params["observation_radius"] == 5.0 and c.params["patrolman"] == "learned"
    assert c.transitions_total > 0 and c.table_version > 0
    with open(os.path.join(trained[0], "config.json")) as f:
        assert json.load(f)["map_text"] == c.config["map_text"]
    model = c.model
    rows = len(model["state"])
    assert rows > 0 and all(len(v) == rows for v in model.values())
    assert np.all((model["action"] >= 0) & (model["action"] < 5))
    assert np.all(model["next_cell"] < m.width * m.height)
    # A model row's next cell is one move (or none) from its cell.
    cells = model["state"]
    dx = np.abs(model["next_cell"] % m.width - cells % m.width)
    dy = np.abs(model["next_cell"] // m.width - cells // m.width)
    assert np.all(dx + dy <= 1)


def test_value_maps(trained):
    c = mndq.load_checkpoint(checkpoint_of(trained))
    v = c.value_map("exit")
    assert v.shape == (c.map.height, c.map.width)
    assert np.all(np.isnan(v[c.map.obstacles])) and not np.any(np.isnan(v[~c.map.obstacles]))
    assert np.array_equal(v, c.value_map(len(c.layout["layer_names"]) - 1), equal_nan=True)
    # values.csv of the run holds the same maps.
    with open(os.path.join(trained[0], "values.csv")) as f:
        rows = [r for r in csv.DictReader(f) if r["layer"] == str(len(c.map.targets))]
    assert rows
    for r in rows:
        assert float(r["max_q"]) == pytest.approx(v[int(r["y"]), int(r["x"])], abs=1e-6)
    with pytest.raises(ValueError, match="layer 'z'"):
        c.value_map("z")


def test_policy_plays_mndq_evals_episodes(trained):
    """The first greedy episode in Python is mndq_eval's trajectory.csv, step for step, and
    Policy.evaluate gives its eval.json."""
    c = mndq.load_checkpoint(checkpoint_of(trained))
    policy = mndq.Policy(c)
    env = policy.make_env()
    with open(os.path.join(trained[1], "trajectory.csv")) as f:
        want = list(csv.DictReader(f))
    obs, info = env.reset(seed=c.seed)
    policy.reset(seed=c.seed)
    got = [(int(obs[1]), int(obs[2]))]
    while True:
        obs, reward, terminated, truncated, info = env.step(policy.act(obs))
        got.append((int(obs[1]), int(obs[2])))
        if terminated or truncated:
            break
    assert got == [(int(r["robot_x"]), int(r["robot_y"])) for r in want]
    with open(os.path.join(trained[1], "eval.json")) as f:
        eval_json = json.load(f)
    mine = policy.evaluate(25)
    for key in ("success_rate", "mean_collisions", "mean_steps", "mean_reward"):
        assert mine[key] == pytest.approx(eval_json[key], abs=1e-12), key
    for key in ("games", "games_mixed", "games_same_action", "games_avoid"):
        # eval.json: protobuf's JSON, 64-bit counts as strings, omitted when 0.
        assert mine[key] == int(eval_json.get(key, 0)), key
    # And the Python loop over 25 episodes, the streams going on between them, gives it too.
    env = policy.make_env()
    steps = []
    for e in range(25):
        s = policy.run_episode(env, seed=c.seed if e == 0 else None)
        steps.append(s["steps"])
    assert np.mean(steps) == pytest.approx(eval_json["mean_steps"], abs=1e-12)


def test_policy_refuses_what_does_not_fit(trained):
    c = mndq.load_checkpoint(checkpoint_of(trained))
    policy = mndq.Policy(c, epsilon=0.2, seed=1)
    obs, _ = policy.make_env().reset(seed=1)
    assert 0 <= policy.act(obs) < 5 and policy.layer >= 0
    for i, value in ((0, 100), (0, -1), (3, 1 << 10), (5, 2)):
        bad = obs.copy()
        bad[i] = value
        with pytest.raises(ValueError, match=rf"obs\[{i}\]"):
            policy.act(bad)
    with pytest.raises(ValueError, match="shape"):
        policy.act(obs[:5])
    with pytest.raises(TypeError, match="integers"):
        policy.act(obs.astype(float))
    d_max = c.params["sensing_range"]
    for i, value, what in ((1, (int(obs[1]) + 1) % 10, "x, y"),
                           (6, d_max + 1, "obs\\[6\\]"),
                           (4, 3, "risk, dx, dy must be 0")):
        bad = obs.copy()
        bad[i] = value
        with pytest.raises(ValueError, match=what):
            policy.act(bad)
    seen = obs.copy()
    seen[5], seen[6], seen[7], seen[4] = 1, 1, 0, 0  # seen at (1, 0), but risk state 0
    with pytest.raises(ValueError, match="risk state is not the offset's"):
        policy.act(seen)
    with pytest.raises(ValueError, match="epsilon"):
        mndq.Policy(c, epsilon=1.5)
    good = c.tables
    tables = dict(good)
    tables["main"] = tables["main"][:10]
    c.tables = tables
    with pytest.raises(ValueError, match=r'tables\["main"\]: must have shape'):
        mndq.Policy(c)
    tables["main"] = good["main"].copy()
    tables["main"][3, 0, 1] = np.nan
    with pytest.raises(ValueError, match="must be finite"):
        mndq.Policy(c)
    tables["main"] = good["main"].astype(str)
    with pytest.raises(TypeError, match="an array of numbers"):
        mndq.Policy(c)
    c.tables = good
    with pytest.raises(TypeError, match="episodes="):
        mndq.Policy(c).evaluate(2.5)


def damaged(tmp_path, name, data):
    path = tmp_path / name
    path.write_bytes(data)
    return str(path)


def test_a_damaged_checkpoint_is_refused_with_its_reason(trained, tmp_path):
    good = open(checkpoint_of(trained), "rb").read()
    flipped = bytearray(good)
    flipped[len(good) // 2] ^= 0x40
    with pytest.raises(FileNotFoundError, match="missing.pb: no such checkpoint file"):
        mndq.load_checkpoint(tmp_path / "missing.pb")
    with pytest.raises(IsADirectoryError, match="is a folder, not a checkpoint file"):
        mndq.load_checkpoint(tmp_path)
    cases = [
        ("empty.pb", b"", "empty.pb"),
        ("garbage.pb", b"not a checkpoint at all, just text\n" * 4, "no MNDQCKPT header"),
        ("truncated.pb", good[:len(good) - 100], "truncated"),
        ("flipped.pb", bytes(flipped), "checksum"),
    ]
    for name, data, reason in cases:
        path = damaged(tmp_path, name, data)
        with pytest.raises(mndq.CheckpointError, match=reason):
            mndq.load_checkpoint(path)
    assert issubclass(mndq.CheckpointError, ValueError)
    with pytest.raises(mndq.CheckpointError):
        mndq.Policy(str(tmp_path / "garbage.pb"))


def test_a_checkpoint_of_another_map_evaluates_on_a_generated_map(trained, tmp_path):
    """What docs/python_example.py does: the tables of a 10x10 run cannot act on another map's
    cells, so it is the checkpoint's own map the policy runs on, and a generated map gets a
    fresh GridWorld with the checkpoint's parameters."""
    c = mndq.load_checkpoint(checkpoint_of(trained))
    env = mndq.GridWorld(map_path("gen_48x48_t6_p2.txt"), **c.params)
    obs, _ = env.reset(seed=1)
    with pytest.raises(ValueError, match="on this checkpoint's map"):
        mndq.Policy(c).act(obs if obs[0] >= 100 else np.array([2300, 0, 0, 0, 0, 0, 0, 0]))
