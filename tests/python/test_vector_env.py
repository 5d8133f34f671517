"""mndq.VectorEnv: N worlds stepped in C++, next-step auto-reset, the GIL released."""
import bisect
import sys
import threading
import time

import numpy as np
import pytest

import mndq
from conftest import map_path

SCENE = map_path("scene2_20x20.txt")


def test_each_sub_environment_is_the_grid_world_seeded_seed_plus_i_through_auto_resets():
    n, seed, steps = 4, 20, 120
    params = {"patrolman": "scripted", "max_steps": 25}  # episodes end often: auto-resets
    vec = mndq.VectorEnv(SCENE, n, **params)
    actions = np.random.default_rng(1).integers(5, size=(steps, n))
    obs, info = vec.reset(seed=seed)
    assert obs.shape == (n, 8) and obs.dtype == np.int32 and np.all(info["steps"] == 0)
    singles = [mndq.GridWorld(SCENE, **params) for _ in range(n)]
    ended = [False] * n
    for i, env in enumerate(singles):
        o, _ = env.reset(seed=seed + i)
        assert np.array_equal(o, obs[i])
    resets = 0
    for t in range(steps):
        obs, reward, terminated, truncated, info = vec.step(actions[t])
        assert reward.dtype == np.float64 and terminated.dtype == np.bool_
        for i, env in enumerate(singles):
            if ended[i]:
                # The step after the end resets it: first observation, reward 0, action unused.
                o, _ = env.reset()
                assert np.array_equal(o, obs[i]) and reward[i] == 0 and info["steps"][i] == 0
                assert not terminated[i] and not truncated[i]
                ended[i] = False
                resets += 1
                continue
            o, r, te, tr, inf = env.step(int(actions[t, i]))
            assert np.array_equal(o, obs[i]) and r == reward[i]
            assert (te, tr) == (terminated[i], truncated[i]) and inf["steps"] == info["steps"][i]
            ev = mndq.decode_events(info["events"])
            for key in ("bump", "caught", "collected", "exit", "approached"):
                assert ev[key][i] == inf[key], key
            target = info["target"][i]
            assert (inf["target"] is None) == (target == -1)
            if target >= 0:
                assert inf["target"] == env.map.target_letters[target]
            ended[i] = te or tr
    assert resets >= n, "no auto-reset was exercised"


def test_spaces_and_metadata():
    vec = mndq.VectorEnv(SCENE, 3)
    assert vec.metadata["autoreset_mode"] == "next_step"
    assert vec.single_action_space.n == 5 and vec.action_space.shape == (3,)
    assert vec.observation_space.shape == (3, 8)
    obs, _ = vec.reset(seed=1)
    assert vec.observation_space.contains(obs)
    assert vec.action_space.contains(vec.action_space.sample())


def test_bad_actions_are_refused_and_the_worlds_go_on():
    vec = mndq.VectorEnv(SCENE, 3)
    with pytest.raises(ValueError, match="before reset"):
        vec.step(np.zeros(3, dtype=np.int64))
    vec.reset(seed=1)
    with pytest.raises(ValueError, match=r"shape \(3,\)"):
        vec.step(np.zeros(4, dtype=np.int64))
    with pytest.raises(ValueError, match=r"shape \(3,\)"):
        vec.step(np.zeros((3, 1), dtype=np.int64))
    with pytest.raises(TypeError, match="integers"):
        vec.step(np.zeros(3))
    with pytest.raises(ValueError, match=r"actions\[1\]=7"):
        vec.step(np.array([0, 7, 0]))
    with pytest.raises(ValueError, match=r"actions\[2\]=-1"):
        vec.step(np.array([0, 0, -1], dtype=np.int8))
    obs, *_ = vec.step(np.array([1, 2, 4], dtype=np.int32))  # other integer dtypes convert
    assert obs.shape == (3, 8)
    obs, *_ = vec.step([0, 1, 2])  # and lists
    with pytest.raises(TypeError, match="integers"):
        vec.step([0.5, 1, 2])
    with pytest.raises(ValueError, match="num_envs"):
        mndq.VectorEnv(SCENE, 0)
    with pytest.raises(TypeError, match="num_envs"):
        mndq.VectorEnv(SCENE, 2.0)


def test_patrol_values_reach_every_world():
    vec = mndq.VectorEnv(SCENE, 2, patrol_epsilon=0.0)
    q = np.zeros((vec.num_patrol_states, 2))
    q[:, 1] = 1.0  # track always
    vec.set_patrol_values(q)
    single = mndq.GridWorld(SCENE, patrol_epsilon=0.0)
    single.set_patrol_values(q)
    actions = np.random.default_rng(3).integers(5, size=(300, 2))
    obs, _ = vec.reset(seed=5)
    o, _ = single.reset(seed=5)
    for t in range(300):
        obs, reward, terminated, truncated, info = vec.step(actions[t])
        o, r, te, tr, inf = single.step(int(actions[t, 0]))
        assert np.array_equal(obs[0], o)
        if te or tr:
            break


def big_vector():
    """Worlds enough for one step() to take milliseconds (small ones: r_o = 1, 10x10)."""
    n = 30_000
    vec = mndq.VectorEnv(map_path("scene2_10x10.txt"), n, observation_radius=1)
    vec.reset(seed=1)
    return vec, n


def test_the_gil_is_released_while_the_worlds_step():
    # A Python thread records when it runs while the main thread is inside step(). Holding the
    # GIL, step() would let it run only at the call's edges (a switch interval, set to 50 µs
    # here); without it, the thread runs in the middle of the call.
    vec, n = big_vector()
    actions = np.random.default_rng(0).integers(5, size=n)
    stamps = []
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            stamps.append(time.perf_counter())

    old = sys.getswitchinterval()
    sys.setswitchinterval(50e-6)
    t = threading.Thread(target=spin)
    t.start()
    inside = 0
    try:
        for _ in range(20):
            t0 = time.perf_counter()
            vec.step(actions)
            t1 = time.perf_counter()
            margin = (t1 - t0) / 4
            snapshot = list(stamps)  # increasing: count the window's by bisection
            inside += (bisect.bisect_left(snapshot, t1 - margin) -
                       bisect.bisect_right(snapshot, t0 + margin))
    finally:
        stop.set()
        t.join()
        sys.setswitchinterval(old)
    assert inside > 0, "no Python ran in the middle of step(): the GIL was held"


def test_two_threads_on_one_vector_env_are_refused_not_raced():
    # step() runs without the GIL: a call from a second thread meanwhile must be refused
    # (RuntimeError), not run on the same worlds at once.
    vec, n = big_vector()
    actions = np.random.default_rng(0).integers(5, size=n)
    refused = []

    def hammer():
        for _ in range(30):
            try:
                vec.step(actions)
            except RuntimeError as e:
                assert "two threads" in str(e)
                refused.append(e)

    threads = [threading.Thread(target=hammer) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert refused, "the threads never overlapped"
    obs, *_ = vec.step(actions)  # and it goes on
    assert obs.shape == (n, 8)


def test_an_actions_array_written_during_the_step_is_no_danger():
    # The caller's array is read once, checked, and the worlds step on that copy: a thread that
    # writes out-of-range actions into it while step() runs without the GIL cannot make a world
    # take them (before the copy, this crashed the interpreter).
    vec, n = big_vector()
    actions = np.zeros(n, dtype=np.int64)
    stop = threading.Event()

    def scribble():
        while not stop.is_set():
            np.copyto(actions, 2**31 - 1)
            np.copyto(actions, 0)

    t = threading.Thread(target=scribble)
    t.start()
    stepped = refused = 0
    try:
        for _ in range(40):
            try:
                obs, *_ = vec.step(actions)
                assert obs.shape == (n, 8)
                stepped += 1
            except ValueError as e:
                assert "must be in [0, 5)" in str(e)
                refused += 1
    finally:
        stop.set()
        t.join()
    assert stepped + refused == 40


def test_held_results_never_change_and_every_actions_layout_reads_the_same():
    n = 5
    a, b = mndq.VectorEnv(SCENE, n, max_steps=9), mndq.VectorEnv(SCENE, n, max_steps=9)
    a.reset(seed=4)
    b.reset(seed=4)
    rng = np.random.default_rng(4)
    held, copies = [], []
    layouts = (
        lambda x: x,                                    # int64, C order: read in place
        lambda x: np.repeat(x, 2)[::2],                 # int64, strided
        lambda x: x.astype(np.int32),                   # another dtype
        lambda x: x.tolist(),                           # a list
        lambda x: np.array(x, dtype=np.int64).byteswap().view(x.dtype.newbyteorder()),
    )
    for i in range(40):
        x = rng.integers(5, size=n)
        ra = a.step(x)
        rb = b.step(layouts[i % len(layouts)](x))
        for u, v in zip(ra[:4], rb[:4]):
            assert np.array_equal(u, v)
        for key in ra[4]:
            assert np.array_equal(ra[4][key], rb[4][key])
        if i % 4 == 0:  # kept: the later steps must not write them
            held.append(ra)
            copies.append(([r.copy() for r in ra[:4]], {k: v.copy() for k, v in ra[4].items()}))
        del ra, rb
    for r, (arrays, info) in zip(held, copies):
        assert all(np.array_equal(u, v) for u, v in zip(r[:4], arrays))
        assert all(np.array_equal(r[4][k], v) for k, v in info.items())
    ids = {id(a.step(np.zeros(n, dtype=np.int64))[0]) for _ in range(30)}
    assert len(ids) <= 4  # dropped arrays come back (python/array_pool.h)


def test_step_takes_one_argument_and_needs_init():
    vec = mndq.VectorEnv(SCENE, 2)
    vec.reset(seed=1)
    vec.step(actions=np.zeros(2, dtype=np.int64))
    with pytest.raises(TypeError, match=r"step\(actions\)"):
        vec.step()
    with pytest.raises(TypeError, match="without __init__"):
        mndq.VectorEnv.__new__(mndq.VectorEnv).step(np.zeros(2, dtype=np.int64))
