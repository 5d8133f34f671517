"""mndq.GridWorld: the Gymnasium API over the C++ environment (docs/python.md)."""
import os

import numpy as np
import pytest

import mndq
from conftest import map_path

SCENE = map_path("scene2_20x20.txt")


def test_spaces_and_the_first_observation():
    env = mndq.GridWorld(SCENE)
    assert env.action_space.n == 5 and env.action_space.shape == ()
    assert env.observation_space.shape == (8,) and env.observation_space.dtype == np.int32
    assert env.observation_space.names == mndq.OBS_FIELDS == (
        "cell", "x", "y", "collected", "risk", "seen", "dx", "dy")
    obs, info = env.reset(seed=1)
    assert obs.dtype == np.int32 and obs.shape == (8,)
    assert env.observation_space.contains(obs)
    m = env.map
    assert (obs[1], obs[2]) == m.robot_start and obs[0] == obs[2] * m.width + obs[1]
    assert info["steps"] == 0 and info["target"] is None and not info["bump"]
    assert info["state"]["robot"] == m.robot_start
    assert info["state"]["patrols"] == m.patrol_starts
    assert mndq.GridWorld(SCENE, stay_action=False).action_space.n == 4


def episode(env, seed, actions):
    out = [env.reset(seed=seed)]
    for a in actions:
        step = env.step(a)
        out.append(step)
        if step[2] or step[3]:
            break
    return out


def same(a, b):
    """Two recorded episodes are equal (arrays compared as arrays)."""
    assert len(a) == len(b)
    for x, y in zip(a, b):
        assert np.array_equal(x[0], y[0])
        assert x[1:] == y[1:]


def test_the_same_seed_gives_the_same_episode_and_another_seed_another():
    actions = np.random.default_rng(5).integers(5, size=400).tolist()
    env = mndq.GridWorld(SCENE, patrolman="scripted")
    first = episode(env, 11, actions)
    same(first, episode(mndq.GridWorld(SCENE, patrolman="scripted"), 11, actions))
    same(first, episode(env, 11, actions))  # reset(seed) starts the stream again
    other = episode(env, 12, actions)
    assert any(not np.array_equal(x[0], y[0]) or x[1:] != y[1:]
               for x, y in zip(first, other)), "seed 12 played seed 11's episode"


def test_reset_without_a_seed_goes_on_with_the_stream():
    actions = np.random.default_rng(2).integers(5, size=60).tolist()
    a = mndq.GridWorld(SCENE, patrolman="scripted", max_steps=30)
    b = mndq.GridWorld(SCENE, patrolman="scripted", max_steps=30)
    episode(a, 4, actions)
    episode(b, 4, actions)
    # The second episodes of both continue one stream: equal to each other.
    same(episode_unseeded(a, actions), episode_unseeded(b, actions))


def episode_unseeded(env, actions):
    out = [env.reset()]
    for x in actions:
        out.append(env.step(x))
        if out[-1][2] or out[-1][3]:
            break
    return out


def test_events_rewards_success_and_timeout():
    # R at (0,0), target a at (1,0), exit at (3,0); the patrolman far down the corridor.
    m = mndq.parse_map("Ra.E..........P\n", "tiny")
    env = mndq.GridWorld(m, target_reward=2.0, exit_reward=3.0, bump_reward=-5.0,
                         step_reward=-0.5, observation_radius=1)
    env.reset(seed=1)
    obs, r, terminated, truncated, info = env.step(0)  # north: off the map
    assert info["bump"] and r == -5.0 - 0.5 and not terminated
    obs, r, terminated, truncated, info = env.step(2)  # east onto a
    assert info["target"] == "a" and info["collected"] and obs[3] == 1 and r == 2.0 - 0.5
    env.step(2)
    obs, r, terminated, truncated, info = env.step(2)  # onto the exit with a collected
    assert info["exit"] and info["success"] and terminated and not truncated
    assert r == -0.5 + 3.0
    with pytest.raises(RuntimeError, match="after the episode ended"):
        env.step(0)
    short = mndq.GridWorld(m, max_steps=3)
    short.reset(seed=1)
    for _ in range(2):
        assert not short.step(4)[3]
    obs, r, terminated, truncated, info = short.step(4)
    assert truncated and not terminated and info["timeout"] and info["steps"] == 3


def test_the_patrolman_is_sensed_within_the_sensing_range():
    env = mndq.GridWorld(SCENE, patrolman="scripted", p_track=1.0)
    seen = 0
    rng = np.random.default_rng(0)
    obs, info = env.reset(seed=3)
    for _ in range(5000):
        obs, r, terminated, truncated, info = env.step(int(rng.integers(5)))
        px, py = info["state"]["patrols"][0]
        if obs[5]:
            seen += 1
            assert (obs[6], obs[7]) == (px - obs[1], py - obs[2])
            assert abs(obs[6]) + abs(obs[7]) <= env.params["sensing_range"] and obs[4] > 0
        else:
            assert obs[4] == 0 and obs[6] == 0 and obs[7] == 0
        if terminated or truncated:
            env.reset()
    assert seen > 0


def test_render_as_text_and_as_rgb():
    env = mndq.GridWorld(SCENE)
    env.reset(seed=1)
    text = env.render()
    rows = text.splitlines()
    assert len(rows) == env.map.height and all(len(r) == env.map.width for r in rows)
    assert rows[0][0] == "R" and "#" in text
    img = mndq.GridWorld(SCENE, render_mode="rgb_array")
    img.reset(seed=1)
    a = img.render()
    assert a.shape == (env.map.height * 8, env.map.width * 8, 3) and a.dtype == np.uint8
    assert len({tuple(p) for p in a.reshape(-1, 3)}) >= 4  # free, obstacle, targets, robot...
    none = mndq.GridWorld(SCENE, render_mode=None)
    none.reset(seed=1)
    assert none.render() is None  # Gymnasium: no render_mode, nothing rendered


def test_bad_input_gets_a_clear_error(tmp_path):
    with pytest.raises(TypeError, match="unknown parameter 'alpah'.*did you mean 'alpha'"):
        mndq.GridWorld(SCENE, alpah=0.1)
    with pytest.raises(ValueError, match=r"observation_radius=-1: must be"):
        mndq.GridWorld(SCENE, observation_radius=-1)
    with pytest.raises(TypeError, match="max_steps="):
        mndq.GridWorld(SCENE, max_steps=1.5)
    with pytest.raises(TypeError, match="stay_action="):
        mndq.GridWorld(SCENE, stay_action=1)
    with pytest.raises(ValueError, match="patrolman"):
        mndq.GridWorld(SCENE, patrolman="lazy")
    bad = tmp_path / "bad.txt"
    bad.write_text("R..\n.Q.\n..E\n")
    with pytest.raises(ValueError, match=r"bad.txt:2:2"):
        mndq.GridWorld(str(bad))
    with pytest.raises(FileNotFoundError, match="nope.txt: no such map file"):
        mndq.GridWorld(os.path.join(str(tmp_path), "nope.txt"))
    with pytest.raises(ValueError, match=r"max_steps=2147483648: must be an int in"):
        mndq.GridWorld(SCENE, max_steps=2**31)
    with pytest.raises(TypeError):
        mndq.GridWorld(42)
    with pytest.raises(ValueError, match="render_mode"):
        mndq.GridWorld(SCENE, render_mode="human")
    env = mndq.GridWorld(SCENE)
    with pytest.raises(ValueError, match="before reset"):
        env.step(0)
    env.reset(seed=1)
    for a in (-1, 5, 10**6):
        with pytest.raises(ValueError, match="action"):
            env.step(a)
    with pytest.raises(TypeError):
        env.step("north")
    with pytest.raises(ValueError, match="patrol values"):
        env.set_patrol_values(np.zeros(3))
    n = env.num_patrol_states
    with pytest.raises(ValueError, match=rf"must have shape \({n}, 2\) or \({2 * n},\)"):
        env.set_patrol_values(np.zeros((2, n)))  # transposed: refused, not read in C order
    q = np.zeros((n, 2))
    q[0, 0] = np.nan
    with pytest.raises(ValueError, match="must be finite"):
        env.set_patrol_values(q)
    with pytest.raises(TypeError, match="an array of numbers"):
        env.set_patrol_values(None)
    env.set_patrol_values(np.zeros(2 * n))  # flat, in [state][behaviour] order
    env.step(np.int64(1))  # numpy integers are actions too
    env.step(action=1)
    for args, kwargs in (((), {}), ((1, 2), {}), ((), {"act": 1})):
        with pytest.raises(TypeError, match=r"step\(action\)"):
            env.step(*args, **kwargs)
    with pytest.raises(TypeError):
        env.step(1.0)
    with pytest.raises(TypeError, match="not a bool"):  # as action_space.contains(True) says
        env.step(True)
    with pytest.raises(TypeError, match="without __init__"):
        mndq.GridWorld.__new__(mndq.GridWorld).step(0)
    with pytest.raises(TypeError, match="without __init__"):  # the method by the type
        mndq._mndq._GridWorld.step(mndq.GridWorld.__new__(mndq.GridWorld), 0)


# Arguments that a method of an object made without __init__ is called with below.
UNMADE_CALLS = {"step": (0,), "set_patrol_values": ([0.0],), "close": None, "unwrapped": None,
                "metadata": None}


@pytest.mark.parametrize("cls", [mndq.GridWorld, mndq.VectorEnv, mndq.Map, mndq._mndq._Policy])
def test_an_object_made_without_init_refuses_its_attributes_not_crashes(cls):
    made = cls.__new__(cls)  # pybind11 would run the methods on memory never constructed
    for name in dir(cls):
        if name.startswith("__"):
            continue
        if cls is not mndq.GridWorld:  # refused at the lookup (RefuseUnmade)
            with pytest.raises((TypeError, AttributeError)):
                getattr(made, name)
            continue
        # GridWorld's lookups are CPython's own (its step's speed): what reads the world is
        # refused when read or called; what does not (close, metadata, unwrapped) may work.
        try:
            value = getattr(made, name)
        except (TypeError, AttributeError):
            continue
        assert name in UNMADE_CALLS or callable(value), name
        if callable(value) and UNMADE_CALLS.get(name, ()) is not None:
            with pytest.raises((TypeError, AttributeError)):
                value(*UNMADE_CALLS.get(name, ()))
    assert "mndq" in repr(made)
    if cls in (mndq.GridWorld, mndq.VectorEnv):  # reset through the type: env.py's super() call
        with pytest.raises(TypeError, match="without __init__"):
            cls.reset(made, seed=1)
        with pytest.raises(TypeError, match="without __init__"):
            cls.__mro__[2].set_patrol_values(made, [0.0])  # _GridWorld, _VectorEnv


def test_a_binding_called_through_the_type_on_another_or_an_unmade_object_is_refused():
    world, vector = mndq.GridWorld(SCENE), mndq.VectorEnv(SCENE, 2)
    for cls, other in ((mndq._mndq._GridWorld, vector), (mndq._mndq._VectorEnv, world)):
        for obj in (object(), other, mndq.load_map(SCENE)):
            for name in ("map", "params", "num_risk_states", "num_patrol_states"):
                with pytest.raises(TypeError, match="not an mndq object of"):
                    getattr(cls, name).fget(obj)
            with pytest.raises(TypeError, match="not an mndq object of"):
                cls.reset(obj)
            with pytest.raises(TypeError, match="not an mndq object of"):
                cls.set_patrol_values(obj, [0.0])
    for name in ("_done",):
        with pytest.raises(TypeError, match="not an mndq object of"):
            getattr(mndq._mndq._GridWorld, name).fget(vector)
    with pytest.raises(TypeError, match="not an mndq object of"):
        mndq._mndq._GridWorld._state(vector)
    unmade = mndq.VectorEnv.__new__(mndq.VectorEnv)
    with pytest.raises(TypeError, match="without __init__"):
        mndq._mndq._VectorEnv.num_envs.fget(unmade)
    with pytest.raises(TypeError, match="without __init__"):
        mndq._mndq._VectorEnv._bench_steps(unmade, 10)
    policy = mndq._mndq._Policy
    for call in (lambda p: policy.layer.fget(p), lambda p: policy.epsilon.fget(p),
                 lambda p: policy.epsilon.fset(p, 0.1), lambda p: policy.reset(p),
                 lambda p: policy.act(p, np.zeros(8, np.int32)), lambda p: policy.evaluate(p, 1, 1),
                 lambda p: policy._patrol_values.fget(p)):
        with pytest.raises(TypeError, match="without __init__|not an mndq object"):
            call(policy.__new__(policy))
        with pytest.raises(TypeError, match="not an mndq object"):
            call(world)
    unmade_map = mndq.Map.__new__(mndq.Map)
    for name in ("width", "height", "source", "obstacles", "robot_start", "exit",
                 "patrol_starts", "targets", "target_letters"):
        for obj in (unmade_map, world):
            with pytest.raises(TypeError, match="without __init__|not an mndq object"):
                getattr(mndq.Map, name).fget(obj)
    with pytest.raises(TypeError, match="without __init__"):
        mndq.Map.render(unmade_map, (0, 0), [], 0)
    assert mndq.Map.width.fget(world.map) == 20  # a map a world returned is one


def test_parameters_are_listed_with_their_defaults():
    assert mndq.PARAMETERS["observation_radius"][1] == 5.0
    assert mndq.PARAMETERS["patrolman"][1] == "learned"
    env = mndq.GridWorld(SCENE)
    assert env.params["max_steps"] == 4 * 20 * 20  # resolved: 0 means 4·W·H
    assert env.params["sensing_range"] == 5


def test_seeds_are_ints_from_0_to_2_to_the_64():
    env = mndq.GridWorld(SCENE)
    for seed in (0, np.int64(7), np.uint64(2**64 - 1), 2**64 - 1):
        env.reset(seed=seed)
    with pytest.raises(ValueError, match=r"seed=-1: must be in \[0, 2\^64\)"):
        env.reset(seed=-1)
    with pytest.raises(ValueError, match="seed="):
        env.reset(seed=2**64)
    for bad in (1.5, "1", True):
        with pytest.raises(TypeError, match="seed="):
            env.reset(seed=bad)


def test_spaces_contain_what_gymnasium_s_do():
    env = mndq.GridWorld(SCENE)
    a = env.action_space
    assert a.contains(3) and a.contains(np.int64(4)) and a.contains(np.array(2))
    assert not a.contains(1.0) and not a.contains(True) and not a.contains(5)
    assert not a.contains(-1) and not a.contains("1")
    obs, _ = env.reset(seed=1)
    o = env.observation_space
    assert o.contains(obs) and not o.contains(obs.astype(float) + 0.5)
    assert not o.contains(obs[:7])
    big = obs.copy()
    big[0] = 10**6
    assert not o.contains(big)
