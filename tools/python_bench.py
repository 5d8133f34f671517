#!/usr/bin/env python3
"""The Python module's speed (docs/performance.md "Python"): steps per second of

  1. mndq.GridWorld.step called from Python, against tools/pure_grid_world.py, a pure-Python
     grid world of the same rules (tests/python/test_pure_grid_world.py: the same episodes), the
     same loop around both (random actions, reset at each episode's end), alternated; then the
     same with the loop reading the info each step (the C++ world's info is made when used);
  2. mndq.VectorEnv with --envs (64) worlds, numpy arrays in and out, random actions (drawn
     before the timing, cycled), on one core; and the same worlds stepped in C++ alone
     (VectorEnv._bench_steps: no arrays to or from Python), to show the split.

  PYTHONPATH=build/python /usr/bin/python3 tools/python_bench.py [--map=...] [--seconds=1] [--repeats=7]
"""
import argparse
import os
import statistics
import sys
import time

import numpy as np

import mndq

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import pure_grid_world  # noqa: E402


def loop_rate(env, seconds, seed, read_info=False):
    """Steps per second of env.step in a plain Python loop, for about `seconds`; read_info: the
    loop reads info["caught"] each step (GridWorld's info makes its items only when used)."""
    # 16 lists of 4,096 actions, made before the timing and cycled. (Rotating one list of 65,536
    # each time, as this loop did, allocated 1 MB every 4,096 steps; as glibc placed it, that
    # cost nothing or page faults that halved GridWorld's figure, depending on the process's
    # heap: the "VM's slow hours" of earlier sessions, docs/performance.md "Python".)
    rng = np.random.default_rng(seed)
    chunks = [rng.integers(5, size=4096).tolist() for _ in range(16)]
    env.reset(seed=seed)
    steps = 0
    start = time.perf_counter()
    while True:
        for a in chunks[(steps >> 12) & 15]:
            obs, reward, terminated, truncated, info = env.step(a)
            if read_info and info["caught"]:
                reward -= 1.0
            if terminated or truncated:
                env.reset()
        steps += 4096
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return steps / elapsed


def vector_rate(vec, seconds, seed):
    rows = list(np.random.default_rng(seed).integers(5, size=(1000, vec.num_envs)))
    vec.reset(seed=seed)
    calls = 0
    start = time.perf_counter()
    while True:
        for a in rows:
            vec.step(a)
        calls += len(rows)
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return calls * vec.num_envs / elapsed


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--map", default=os.path.join(HERE, "..", "deploy", "maps",
                                                  "scene2_20x20.txt"))
    ap.add_argument("--seconds", type=float, default=1.0, help="per measurement")
    ap.add_argument("--repeats", type=int, default=7, help="medians of these; the VM drifts")
    ap.add_argument("--envs", type=int, default=64)
    args = ap.parse_args()
    if args.seconds <= 0 or args.repeats < 1 or args.envs < 1:
        ap.error("--seconds must be > 0, --repeats and --envs >= 1")
    mp = os.path.normpath(args.map)
    print(f"map {mp}; {os.cpu_count()} cores; python {sys.version.split()[0]}; "
          f"{args.repeats} repeats of {args.seconds:g} s, medians")

    cpp, pure = [], []
    for r in range(args.repeats):  # alternated: drifts in the machine's speed hit both
        cpp.append(loop_rate(mndq.GridWorld(mp), args.seconds, r + 1))
        pure.append(loop_rate(pure_grid_world.PureGridWorld(mp), args.seconds, r + 1))
    c, p = statistics.median(cpp), statistics.median(pure)
    print(f"GridWorld.step from Python      {c / 1e3:9.1f} k steps/s")
    print(f"pure-Python grid world          {p / 1e3:9.1f} k steps/s")
    print(f"ratio                           {c / p:9.1f} x   (goal: >= 20 x; runs "
          f"{', '.join(f'{a / b:.1f}' for a, b in zip(cpp, pure))})")
    cpp, pure = [], []
    for r in range(args.repeats):
        cpp.append(loop_rate(mndq.GridWorld(mp), args.seconds, r + 1, read_info=True))
        pure.append(loop_rate(pure_grid_world.PureGridWorld(mp), args.seconds, r + 1,
                              read_info=True))
    c, p = statistics.median(cpp), statistics.median(pure)
    print(f"the same, info read each step   {c / 1e3:9.1f} k against {p / 1e3:.1f} k steps/s: "
          f"{c / p:.1f} x")

    vec = mndq.VectorEnv(mp, args.envs)
    rates = [vector_rate(vec, args.seconds, r + 1) for r in range(args.repeats)]
    v = statistics.median(rates)
    print(f"VectorEnv({args.envs}).step, numpy in/out {v / 1e6:9.2f} M steps/s "
          f"(goal: >= 10 M; runs {', '.join(f'{x / 1e6:.2f}' for x in rates)})")
    k = max(1, int(2e6 / args.envs))
    vec.reset(seed=1)
    alone = k * args.envs / vec._bench_steps(k)
    print(f"the same worlds in C++ alone    {alone / 1e6:9.2f} M steps/s "
          f"({1e9 / alone:.0f} ns a step; the rest is Python's and numpy's)")


if __name__ == "__main__":
    main()
