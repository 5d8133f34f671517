#!/usr/bin/env python3
"""A trained checkpoint from Python (docs/python.md "Example"): evaluates its greedy policy on its
generated map, in C++ (Policy.evaluate, mndq_eval's figures) and episode by episode from Python,
prints one episode as text, and plots the value map of every layer with matplotlib.

  build/bin/mndq_mapgen --width=16 --height=16 --targets=3 --seed=7 --out=runs/gen16.txt
  build/bin/mndq_train --map=runs/gen16.txt --actors=1 --episodes=400 --out=runs/py
  PYTHONPATH=build/python /usr/bin/python3 docs/python_example.py runs/py/checkpoint.pb
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")  # files, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import mndq  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description="evaluate a checkpoint and plot its value maps")
    ap.add_argument("checkpoint")
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--out", help="the plot (default: value_maps.png beside the checkpoint)")
    args = ap.parse_args()

    try:
        ckpt = mndq.load_checkpoint(args.checkpoint)
    except mndq.CheckpointError as e:  # a damaged file, or no checkpoint at all
        raise SystemExit(f"python_example: {e}")
    print(ckpt)
    print(f"map {ckpt.map}")

    policy = mndq.Policy(ckpt)
    e = policy.evaluate(args.episodes)  # C++, the streams of mndq_eval: its eval.json
    print(f"greedy evaluation in C++, {e['episodes']} episodes: success "
          f"{100 * e['success_rate']:.1f}%, collisions {e['mean_collisions']:.3f}, "
          f"steps {e['mean_steps']:.1f}")

    env = policy.make_env()  # the checkpoint's map and parameters, its patrolman's Q_p
    results = [policy.run_episode(env, seed=ckpt.seed if i == 0 else None)
               for i in range(args.episodes)]
    print(f"the same from Python, episode by episode: success "
          f"{100 * np.mean([r['success'] for r in results]):.1f}%, collisions "
          f"{np.mean([r['collisions'] for r in results]):.3f}, steps "
          f"{np.mean([r['steps'] for r in results]):.1f}")

    frames = policy.run_episode(env, seed=ckpt.seed, render=True)["frames"]
    print(f"the first episode's last frame (of {len(frames)}):\n{frames[-1]}")

    names = ckpt.layout["layer_names"]
    fig, axes = plt.subplots(1, len(names), figsize=(3.2 * len(names), 3.4), squeeze=False)
    for ax, name in zip(axes[0], names):
        values = ckpt.value_map(name)
        im = ax.imshow(values, cmap="viridis")
        tx, ty = ckpt.map.exit if name == "exit" else ckpt.map.targets[names.index(name)]
        ax.plot(tx, ty, marker="*", color="red", markersize=12)
        ax.set_title(f"layer {name}: max_a Q")
        ax.set_xticks([])
        ax.set_yticks([])
        fig.colorbar(im, ax=ax, shrink=0.8)
    fig.suptitle(f"{ckpt.algo}, {os.path.basename(ckpt.config['map_path'])}: value maps")
    fig.tight_layout()
    out = args.out or os.path.join(os.path.dirname(os.path.abspath(args.checkpoint)),
                                   "value_maps.png")
    fig.savefig(out, dpi=100)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
