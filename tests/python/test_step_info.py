"""GridWorld's info (python/step_info.h) and observations (python/array_pool.h): an mndq.Info fills
itself when first used, and whatever touches it first sees the dict a plain one would be; an
observation array is reused only when nobody else holds it."""
import copy
import json
import pickle
import weakref

import numpy as np
import pytest

import mndq
from conftest import map_path

SCENE = map_path("scene2_20x20.txt")
ACTIONS = [2, 2, 1, 1, 4, 3, 0, 2, 2, 2, 1, 1, 1, 0, 3]


def infos():
    """The reset's and each step's info of two episodes, untouched: a wander on scene2 (bumps,
    the patrolman) and one through every event (bump, target a, the exit: success)."""
    env = mndq.GridWorld(SCENE)
    out = [env.reset(seed=7)[1]]
    for a in ACTIONS:
        out.append(env.step(a)[4])
    tiny = mndq.GridWorld(mndq.parse_map("Ra.E..........P\n", "tiny"), observation_radius=1)
    out.append(tiny.reset(seed=1)[1])
    for a in (0, 2, 2, 2):  # off the map, onto a, on, onto the exit
        out.append(tiny.step(a)[4])
    return out


PLAIN = [dict(i) for i in infos()]
EVENT_KEYS = ("bump", "caught", "collected", "exit", "success", "timeout", "approached", "target",
              "steps")  # what each should read as

# First uses: each is applied to an untouched Info and to its plain twin, results compared.
READS = {
    "getitem": lambda d: d["bump"],
    "events": lambda d: [d[k] for k in EVENT_KEYS],  # answered without filling
    "made key": lambda d: d["".join(["cau", "ght"])],  # an equal key that is not the literal
    "nested": lambda d: d["state"]["patrols"],
    "missing": lambda d: pytest.raises(KeyError, lambda: d["nope"]).type,
    "len": len,
    "in": lambda d: ("target" in d, "nope" in d),
    "iter": list,
    "sorted": sorted,
    "reversed": lambda d: list(reversed(d)),
    "keys": lambda d: list(d.keys()),
    "values": lambda d: list(d.values()),
    "items": lambda d: list(d.items()),
    "get": lambda d: (d.get("steps"), d.get("nope", 5)),
    "eq": lambda d: d == PLAIN_NOW[0],
    "req": lambda d: PLAIN_NOW[0] == d,
    "ne": lambda d: d != {},
    "repr": repr,
    "str": str,
    "bool": bool,
    "dict": dict,
    "splat": lambda d: {**d},
    "kwargs": lambda d: (lambda **kw: kw)(**d),
    "or": lambda d: d | {"x": 1},
    "ror": lambda d: {"x": 1} | d,
    "copy": lambda d: d.copy(),
    "copy.copy": lambda d: dict(copy.copy(d)),
    "deepcopy": lambda d: dict(copy.deepcopy(d)),
    "pickle": lambda d: dict(pickle.loads(pickle.dumps(d))),
    "json": lambda d: json.dumps(d, sort_keys=True),
    "isinstance": lambda d: isinstance(d, dict),
}
# Writes: the dict each leaves, and what each returns.
WRITES = {
    "setitem": lambda d: d.__setitem__("episode", {"r": 1.0}),
    "delitem": lambda d: d.__delitem__("bump"),
    "setdefault": lambda d: (d.setdefault("steps", -1), d.setdefault("x", 1)),
    "pop": lambda d: d.pop("caught"),
    "popitem": lambda d: d.popitem(),
    "update": lambda d: d.update({"bump": 7}, y=2),
    "ior": lambda d: d.__ior__({"z": 3}),
    "clear": lambda d: d.clear(),
}
PLAIN_NOW = [None]


@pytest.mark.parametrize("name", sorted(READS))
def test_a_first_read_sees_the_plain_dict(name):
    for lazy, plain in zip(infos(), PLAIN):
        assert type(lazy) is mndq.Info
        PLAIN_NOW[0] = plain
        got, want = READS[name](lazy), READS[name](dict(plain))
        if name in ("repr", "str"):
            assert got == want
        else:
            assert got == want and type(got) is type(want), name
        assert dict(lazy) == plain


@pytest.mark.parametrize("name", sorted(WRITES))
def test_a_first_write_acts_on_the_filled_dict(name):
    for lazy, plain in zip(infos(), PLAIN):
        twin = copy.deepcopy(plain)
        ret = WRITES[name](lazy)
        want = WRITES[name](twin)
        if name != "ior":
            assert ret == want
        assert dict(lazy) == twin


def test_info_is_an_unhashable_dict_and_python_made_infos_are_plain():
    info = infos()[3]
    with pytest.raises(TypeError):
        hash(info)
    made = mndq.Info(a=1)
    assert made == {"a": 1} and len(made) == 1 and dict(made) == {"a": 1}
    assert json.loads(json.dumps(infos()[1])) == json.loads(json.dumps(PLAIN[1]))
    with pytest.raises(TypeError):
        class Sub(mndq.Info):  # noqa: F841  (not a base type: every Info is the module's)
            pass


def test_held_observations_and_results_never_change():
    env = mndq.GridWorld(SCENE)
    held = [env.reset(seed=3)[0]]
    copies = [held[0].copy()]
    results, result_copies = [], []
    rng = np.random.default_rng(3)
    for i in range(300):
        step = env.step(int(rng.integers(5)))
        obs, _, terminated, truncated, _ = step
        held.append(obs)
        copies.append(obs.copy())
        if i % 3 == 0:  # whole results kept too
            results.append(step)
            result_copies.append((obs.copy(), *step[1:4], dict(step[4])))
        del step
        if terminated or truncated:
            held.append(env.reset()[0])
            copies.append(held[-1].copy())
    assert len({id(o) for o in held}) == len(held)
    for o, c in zip(held, copies):
        assert np.array_equal(o, c)
    assert len({id(r) for r in results}) == len(results)
    for r, c in zip(results, result_copies):
        assert np.array_equal(r[0], c[0]) and r[1:4] == c[1:4] and r[4] == c[4]


def test_dropped_observations_are_reused_and_altered_ones_are_not():
    env = mndq.GridWorld(SCENE)
    env.reset(seed=3)
    ids = set()
    for _ in range(50):
        ids.add(id(env.step(4)[0]))  # stay: the episode goes on
    assert len(ids) <= 4  # the pool's slots, not 50 arrays

    def alter_shape(o):
        o.shape = (2, 4)

    def alter_dtype(o):
        o.dtype = np.uint32

    def read_only(o):
        o.flags.writeable = False

    for alter in (alter_shape, alter_dtype, read_only):
        for _ in range(8):  # every slot of the pool
            obs = env.step(4)[0]
            alter(obs)
            del obs
        for _ in range(8):
            obs = env.step(4)[0]
            assert obs.shape == (8,) and obs.dtype == np.int32 and obs.flags.writeable, alter
    kept = []
    for _ in range(8):  # dropped, but a weak reference remains: not rewritten under it
        obs = env.step(4)[0]
        kept.append((weakref.ref(obs), obs.copy()))
        del obs
    for _ in range(8):
        env.step(4)
    for ref, was in kept:  # gone with the pool's reference, or as it was
        assert ref() is None or np.array_equal(ref(), was)
    assert any(ref() is not None for ref, _ in kept)


def test_dropped_infos_are_reused_and_filled_ones_are_not():
    env = mndq.GridWorld(SCENE)
    env.reset(seed=3)
    ids = set()
    for _ in range(50):
        ids.add(id(env.step(4)[4]))  # stay: the episode goes on
    assert len(ids) <= 4  # the pool's slots (python/step_info.h InfoPool), not 50 dicts
    for n in range(8):  # filled by a write, then dropped: released, never handed out again
        info = env.step(4)[4]
        info["mine"] = n
        del info
    held = []
    for _ in range(8):
        info = env.step(4)[4]
        assert "mine" not in info and len(info) == len(PLAIN[1])
        held.append(info)
    assert [i["steps"] for i in held] == list(range(59, 67))
    for n in range(8):  # altered by dict's own methods, which leave it unfilled: not reused
        info = env.step(4)[4]
        dict.__delitem__(info, "steps")
        dict.__setitem__(info, "mine", n)
        del info
    for _ in range(8):
        assert "mine" not in env.step(4)[4]


def test_an_env_its_last_info_refers_to_is_collected():
    import gc

    class Tag:
        pass

    env = mndq.GridWorld(SCENE)
    env.reset(seed=1)
    info = env.step(4)[4]
    info["env"] = env  # a cycle through the result the world keeps
    alive = weakref.ref(env)
    del env, info
    gc.collect()
    assert alive() is None


def test_a_step_inside_a_step_gets_its_own_result():
    env = mndq.GridWorld(SCENE)
    env.reset(seed=1)
    inner = []

    class Bomb:
        def __del__(self):  # runs while the outer step drops the last info
            inner.append(env.step(4))

    info = env.step(4)[4]
    info["bomb"] = Bomb()
    del info
    env.step(4)  # the result tuple lets go of it: only the world's pool holds it now
    assert not inner
    outer = env.step(4)  # which releases it, a filled info nobody holds, as it starts
    assert inner and inner[0] is not outer
    assert outer[4]["steps"] == 3 and inner[0][4]["steps"] == 4
