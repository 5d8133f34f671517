#!/usr/bin/python3
"""Plots of a run folder (README "Plots"), with Debian's matplotlib.

  tools/plot.py trajectory RUN_DIR   # RUN_DIR/trajectory.png and .svg
  tools/plot.py curves RUN_DIR       # RUN_DIR/curves.png and .svg (from episodes.csv)

trajectory: the map from RUN_DIR/config.json (obstacles, targets, exit), the robot's path
(red) and the patrolman's (blue) from trajectory.csv, and at each key step (a target
collected, a catch, the end) both positions with the robot's sensing range (d_max, Manhattan:
a diamond) and the patrolman's observation radius (r_o: a circle).
curves: reward and steps per training episode, with a moving average over 20 episodes.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle, Polygon, Rectangle  # noqa: E402


def fail(message):
    print(f"plot.py: {message}", file=sys.stderr)
    sys.exit(2)


def read_csv(path):
    try:
        with open(path, newline="") as f:
            return list(csv.DictReader(f))
    except OSError as e:
        fail(f"{path}: {e.strerror}")


def read_config(run_dir):
    path = os.path.join(run_dir, "config.json")
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{path}: {e}")


def map_rows(config):
    return [line for line in config["map_text"].split("\n")
            if line.strip() and not line.startswith(";")]


def save(fig, run_dir, name):
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(run_dir, f"{name}.{ext}"), dpi=120, bbox_inches="tight")
    plt.close(fig)
    print(os.path.join(run_dir, f"{name}.png"))


def plot_trajectory(run_dir):
    config = read_config(run_dir)
    rows = map_rows(config)
    steps = read_csv(os.path.join(run_dir, "trajectory.csv"))
    if not steps:
        fail(f"{run_dir}/trajectory.csv: no steps")
    height, width = len(rows), len(rows[0])
    params = config.get("params", {})
    r_o = float(params.get("observation_radius", 5))
    d_max = int(params.get("sensing_range", int(r_o)))

    fig, ax = plt.subplots(figsize=(max(5, width * 0.42), max(5, height * 0.42)))
    for y, row in enumerate(rows):
        for x, ch in enumerate(row):
            if ch == "#":
                ax.add_patch(Rectangle((x - 0.5, y - 0.5), 1, 1, color="0.25"))
            elif "a" <= ch <= "z":
                ax.add_patch(Circle((x, y), 0.32, fill=False, lw=2, color="tab:green"))
                ax.text(x, y, ch, ha="center", va="center", fontsize=9, color="tab:green")
            elif ch == "E":
                ax.add_patch(Rectangle((x - 0.45, y - 0.45), 0.9, 0.9, fill=False, lw=2,
                                       color="tab:purple"))
                ax.text(x, y - 0.72, "exit", ha="center", va="center", fontsize=7,
                        color="tab:purple")
    rx = [int(s["robot_x"]) for s in steps]
    ry = [int(s["robot_y"]) for s in steps]
    ax.plot(rx, ry, "-", color="tab:red", lw=2, alpha=0.8, label="robot")
    ax.plot(rx[0], ry[0], "o", color="tab:red", ms=9)
    has_patrol = int(steps[0]["patrol_x"]) >= 0
    if has_patrol:
        px = [int(s["patrol_x"]) for s in steps]
        py = [int(s["patrol_y"]) for s in steps]
        ax.plot(px, py, "--", color="tab:blue", lw=1.5, alpha=0.7, label="patrolman")
    # Key steps: collections, catches, the last step.
    keys = [i for i, s in enumerate(steps)
            if "target:" in s["event"] or "caught" in s["event"] or i == len(steps) - 1]
    for n, i in enumerate(keys):
        x, y = rx[i], ry[i]
        diamond = [(x + d_max, y), (x, y + d_max), (x - d_max, y), (x, y - d_max)]
        ax.add_patch(Polygon(diamond, closed=True, fill=False, ls=":", lw=1, color="tab:red",
                             alpha=0.45))
        ax.plot(x, y, "o", color="tab:red", ms=7)
        ax.annotate(f"{n + 1}: step {steps[i]['step']}", (x, y), textcoords="offset points",
                    xytext=(6, 6), fontsize=7, color="tab:red")
        if has_patrol:
            ax.add_patch(Circle((px[i], py[i]), r_o, fill=False, ls=":", lw=1, color="tab:blue",
                                alpha=0.45))
            ax.plot(px[i], py[i], "o", color="tab:blue", ms=7)
            ax.annotate(f"{n + 1}", (px[i], py[i]), textcoords="offset points", xytext=(-10, -10),
                        fontsize=7, color="tab:blue")
    last = steps[-1]["event"]
    outcome = "success" if "success" in last else ("timeout" if "timeout" in last else last)
    collisions = sum(("bump" in s["event"]) + ("caught" in s["event"]) for s in steps)
    ax.set_title(f"{config.get('algo', '?')} on {os.path.basename(config.get('map_path', '?'))}: "
                 f"{len(steps) - 1} steps, {collisions} collision{'' if collisions == 1 else 's'}, "
                 f"{outcome}", fontsize=10)
    ax.set_xlim(-0.5, width - 0.5)
    ax.set_ylim(height - 0.5, -0.5)  # row 0 at the top, as in the map file
    ax.set_aspect("equal")
    ax.set_xticks(range(width))
    ax.set_yticks(range(height))
    ax.tick_params(labelsize=7)
    ax.grid(True, lw=0.3, color="0.85")
    ax.set_xlabel("x (column)")
    ax.set_ylabel("y (row)")
    from matplotlib.lines import Line2D
    handles = [
        Line2D([], [], color="tab:red", lw=2, label="robot path"),
        Line2D([], [], color="tab:blue", lw=1.5, ls="--", label="patrolman path"),
        Line2D([], [], color="tab:red", marker="o", ls="", label="robot at key step n"),
        Line2D([], [], color="tab:blue", marker="o", ls="", label="patrolman at key step n"),
        Line2D([], [], color="tab:red", ls=":", label=f"robot's sensing range (d_max {d_max})"),
        Line2D([], [], color="tab:blue", ls=":", label=f"patrolman's view (r_o {r_o:g})"),
        Line2D([], [], color="tab:green", marker="o", ls="", mfc="none", label="target"),
        Line2D([], [], color="tab:purple", marker="s", ls="", mfc="none", label="exit"),
        Rectangle((0, 0), 1, 1, color="0.25", label="obstacle"),
    ]
    if not has_patrol:
        handles = [h for h in handles if "patrolman" not in h.get_label()]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1), fontsize=8,
              title="key steps: targets, catches, end", title_fontsize=8)
    save(fig, run_dir, "trajectory")


def moving_average(values, n=20):
    out, total = [], 0.0
    for i, v in enumerate(values):
        total += v
        if i >= n:
            total -= values[i - n]
        out.append(total / min(i + 1, n))
    return out


def plot_curves(run_dir):
    rows = read_csv(os.path.join(run_dir, "episodes.csv"))
    if not rows:
        fail(f"{run_dir}/episodes.csv: no episodes")
    episodes = list(range(1, len(rows) + 1))
    fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for ax, key, label in ((axes[0], "reward", "reward"), (axes[1], "steps", "steps")):
        values = [float(r[key]) for r in rows]
        ax.plot(episodes, values, color="0.75", lw=0.8, label="per episode")
        average = moving_average(values)
        ax.plot(episodes, average, color="tab:red", lw=2, label="moving average (20)")
        # The first episodes (a random walk) would flatten the rest: show from the average's
        # range, and say so.
        low, high = min(average[10:] or average), max(average[10:] or average)
        pad = 0.15 * (high - low or 1)
        ax.set_ylim(low - pad, high + pad)
        ax.text(0.01, 0.02, "axis fitted to episodes 11 on", transform=ax.transAxes,
                ha="left", fontsize=7, color="0.4")
        ax.set_ylabel(label)
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=8, loc="upper right" if key == "steps" else "lower right")
    axes[1].set_xlabel("training episode")
    config = read_config(run_dir)
    axes[0].set_title(f"{config.get('algo', '?')} on "
                      f"{os.path.basename(config.get('map_path', '?'))}", fontsize=10)
    save(fig, run_dir, "curves")


def main(argv):
    if len(argv) != 3 or argv[1] not in ("trajectory", "curves"):
        fail("usage: plot.py trajectory|curves RUN_DIR")
    if not os.path.isdir(argv[2]):
        fail(f"{argv[2]}: not a folder")
    {"trajectory": plot_trajectory, "curves": plot_curves}[argv[1]](argv[2])


if __name__ == "__main__":
    main(sys.argv)
