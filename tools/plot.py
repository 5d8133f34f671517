#!/usr/bin/python3
"""Plots of a run folder (docs/training.md "Plots"), with Debian's matplotlib.

  tools/plot.py trajectory RUN_DIR   # RUN_DIR/trajectory.png and .svg
  tools/plot.py curves RUN_DIR       # RUN_DIR/curves.png and .svg (from episodes.csv)
  tools/plot.py risk RUN_DIR         # RUN_DIR/risk.png and .svg (from risk.csv)
  tools/plot.py values RUN_DIR       # RUN_DIR/values.png and .svg (from values.csv)
  tools/plot.py experiment OUT_DIR   # OUT_DIR/plots/: mndq_experiment's figures

trajectory: the map from RUN_DIR/config.json (obstacles, targets, exit), the robot's path
(red) and the patrolman's (blue) from trajectory.csv, and at each key step (a target
collected, a catch, the end) both positions with the robot's sensing range (d_max, Manhattan:
a diamond) and the patrolman's observation radius (r_o: a circle); the key-step labels go
where they overlap no other label (place_labels).
curves: reward and steps per training episode, with a moving average over 20 episodes; beyond
5000 episodes (a distributed run), means over logarithmic bins on a logarithmic episode axis.
risk: the contour of max_a Q_e over the patrolman's offset from the robot (the paper's Fig. 8c).
values: the per-layer value maps max_a Q_i(S, ·) over the map, one panel per layer (Fig. 7).
trajectory marks the steps in which the patrolman tracked the robot (small triangles).
experiment: from mndq_experiment's curves.csv, one figure per suite and map with the mean
reward, steps and collisions per episode over the seeds (±1 std bands for reward and steps)
per algorithm (Fig. 10, 13, 15);
the seed-1 trajectories of every algorithm on each map side by side (Fig. 16); each seed-1 run
folder's trajectory and risk plots (Fig. 11, 12, 14; Fig. 8c).
"""
import csv
import json
import math
import os
import sys

try:
    import matplotlib
except ImportError:
    print("plot.py: python3-matplotlib is not installed (deploy/setup.sh installs it)",
          file=sys.stderr)
    sys.exit(3)

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle, Polygon, Rectangle  # noqa: E402


def fail(message):
    """The message on stderr, named by the program (plot.py or a tool importing it); exit 2."""
    print(f"{os.path.basename(sys.argv[0])}: {message}", file=sys.stderr)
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


def save(fig, run_dir, name, say=True):
    """run_dir/name.png and .svg; says the .png's path unless say is False."""
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(run_dir, f"{name}.{ext}"), dpi=120, bbox_inches="tight")
    plt.close(fig)
    if say:
        print(os.path.join(run_dir, f"{name}.png"))


def read_trajectory(run_dir):
    config = read_config(run_dir)
    steps = read_csv(os.path.join(run_dir, "trajectory.csv"))
    if not steps:
        fail(f"{run_dir}/trajectory.csv: no steps")
    return config, steps


def plot_trajectory(run_dir):
    config, steps = read_trajectory(run_dir)
    rows = map_rows(config)
    height, width = len(rows), len(rows[0])
    fig, ax = plt.subplots(figsize=(max(5, width * 0.42), max(5, height * 0.42)))
    place_labels(draw_trajectory(ax, config, steps, legend=True))
    save(fig, run_dir, "trajectory")


def draw_trajectory(ax, config, steps, legend, title=None):
    rows = map_rows(config)
    height, width = len(rows), len(rows[0])
    params = config.get("params", {})
    r_o = float(params.get("observation_radius", 5))
    d_max = int(params.get("sensing_range", int(r_o)))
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
        # Where the patrolman tracked the robot (its behaviour in that step: trajectory.csv's
        # patrolman column; absent in files from before it was recorded).
        tracked = [i for i, s in enumerate(steps) if s.get("patrolman") == "track"]
        ax.plot([px[i] for i in tracked], [py[i] for i in tracked], "^", color="tab:blue",
                ms=4, alpha=0.8, ls="")
    # Key steps: collections, catches, the last step.
    # (at most the first 3 catches: a policy caught every few steps would bury the picture).
    catches = [i for i, s in enumerate(steps) if "caught" in s["event"]]
    keys = sorted(set([i for i, s in enumerate(steps) if "target:" in s["event"]] + catches[:3]
                      + [len(steps) - 1]))
    # Key-step labels are placed once the figure's layout is final (place_labels), clear of
    # each other, of the markers and as far as they can of the paths.
    labels = []
    marks = [(rx[i], ry[i]) for i in keys] + [(rx[0], ry[0])]
    if has_patrol:
        marks += [(px[i], py[i]) for i in keys]
    marks += [(x, y) for y, row in enumerate(rows) for x, ch in enumerate(row)
              if ch == "E" or "a" <= ch <= "z"]
    marks += [(x, y - 0.72) for y, row in enumerate(rows) for x, ch in enumerate(row)
              if ch == "E"]  # the word "exit"
    # Points a label should rather not cover: the paths, and the obstacles (red on dark grey
    # is hard to read), in quarter cells.
    lines = [list(zip(rx, ry))] + ([list(zip(px, py))] if has_patrol else [])
    lines += [[(x + dx, y + dy)] for y, row in enumerate(rows) for x, ch in enumerate(row)
              if ch == "#" for dx in (-0.25, 0.25) for dy in (-0.25, 0.25)]
    for n, i in enumerate(keys):
        x, y = rx[i], ry[i]
        diamond = [(x + d_max, y), (x, y + d_max), (x - d_max, y), (x, y - d_max)]
        ax.add_patch(Polygon(diamond, closed=True, fill=False, ls=":", lw=1, color="tab:red",
                             alpha=0.45))
        ax.plot(x, y, "o", color="tab:red", ms=7)
        labels.append((f"{n + 1}: step {steps[i]['step']}", (x, y), "tab:red"))
        if has_patrol:
            ax.add_patch(Circle((px[i], py[i]), r_o, fill=False, ls=":", lw=1, color="tab:blue",
                                alpha=0.45))
            ax.plot(px[i], py[i], "o", color="tab:blue", ms=7)
            labels.append((f"{n + 1}", (px[i], py[i]), "tab:blue"))
    last = steps[-1]["event"]
    outcome = "success" if "success" in last else ("timeout" if "timeout" in last else last)
    collisions = sum(("bump" in s["event"]) + ("caught" in s["event"]) for s in steps)
    summary = (f"{len(steps) - 1} steps, {collisions} collision{'' if collisions == 1 else 's'}, "
               f"{outcome}")
    if title is None:
        title = (f"{config.get('algo', '?')} on "
                 f"{os.path.basename(config.get('map_path', '?'))}: {summary}")
    else:
        title = f"{title}\n{summary}"
    ax.set_title(title, fontsize=10)
    ax.set_xlim(-0.5, width - 0.5)
    ax.set_ylim(height - 0.5, -0.5)  # row 0 at the top, as in the map file
    ax.set_aspect("equal")
    ax.set_xticks(range(0, width, 1 if width <= 10 else 2))
    ax.set_yticks(range(0, height, 1 if height <= 10 else 2))
    ax.tick_params(labelsize=7)
    ax.grid(True, lw=0.3, color="0.85")
    ax.set_xlabel("x (column)")
    ax.set_ylabel("y (row)")
    pending = (ax, labels, marks, lines)
    if not legend:
        return pending
    from matplotlib.lines import Line2D
    handles = [
        Line2D([], [], color="tab:red", lw=2, label="robot path"),
        Line2D([], [], color="tab:blue", lw=1.5, ls="--", label="patrolman path"),
        Line2D([], [], color="tab:red", marker="o", ls="", label="robot at key step n"),
        Line2D([], [], color="tab:blue", marker="o", ls="", label="patrolman at key step n"),
        Line2D([], [], color="tab:blue", marker="^", ls="", ms=4,
               label="patrolman tracked (else patrolled)"),
        Line2D([], [], color="tab:red", ls=":", label=f"robot's sensing range (d_max {d_max})"),
        Line2D([], [], color="tab:blue", ls=":", label=f"patrolman's view (r_o {r_o:g})"),
        Line2D([], [], color="tab:green", marker="o", ls="", mfc="none", label="target"),
        Line2D([], [], color="tab:purple", marker="s", ls="", mfc="none", label="exit"),
        Rectangle((0, 0), 1, 1, color="0.25", label="obstacle"),
    ]
    if not has_patrol:
        handles = [h for h in handles if "patrolman" not in h.get_label()]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1), fontsize=8,
              title="key steps: targets, first 3 catches, end", title_fontsize=8)
    return pending


# Where a label may go around its point: offset in points, alignment; nearest first.
LABEL_SPOTS = [((dx * r, dy * r), ha, va)
               for r in (1, 2, 3.2)
               for (dx, dy), ha, va in (((5, 5), "left", "bottom"), ((-5, 5), "right", "bottom"),
                                        ((5, -5), "left", "top"), ((-5, -5), "right", "top"),
                                        ((0, 7), "center", "bottom"), ((0, -7), "center", "top"),
                                        ((7, 0), "left", "center"), ((-7, 0), "right", "center"))]


def place_labels(pending):
    """Puts draw_trajectory's labels where they overlap nothing, call after the final layout.

    Each label takes, of LABEL_SPOTS, the one that costs least: overlapping a label placed
    before it or leaving the axes costs most, then covering a marker, then each point of a
    path (cells and half cells) or an obstacle under it; a farther spot costs a little more
    than a nearer one."""
    ax, labels, marks, lines = pending  # lines: paths, and one-point "lines" of obstacles
    renderer = ax.figure.canvas.get_renderer()
    frame = ax.get_window_extent(renderer)
    to_px = ax.transData.transform
    mark_px = to_px(marks) if marks else []
    path_px = []
    for line in lines:
        for (x0, y0), (x1, y1) in zip(line, line[1:] + line[-1:]):
            path_px += [(x0, y0), ((x0 + x1) / 2, (y0 + y1) / 2)]
    path_px = to_px(path_px) if path_px else []
    placed = []
    for text, (x, y), colour in labels:
        best = None
        for rank, (offset, ha, va) in enumerate(LABEL_SPOTS):
            label = ax.annotate(text, (x, y), textcoords="offset points", xytext=offset, ha=ha,
                                va=va, fontsize=7, color=colour)
            box = label.get_window_extent(renderer)
            inside = (box.x0 >= frame.x0 and box.x1 <= frame.x1 and box.y0 >= frame.y0
                      and box.y1 <= frame.y1)
            pad = box.padded(2)
            cost = (1000 * sum(pad.overlaps(b) for b in placed) + 1000 * (not inside)
                    + 100 * sum(pad.padded(3).contains(*p) for p in mark_px)
                    + 10 * sum(pad.contains(*p) for p in path_px) + rank)
            if best is None or cost < best[0]:
                if best is not None:
                    best[1].remove()
                best = (cost, label, box)
            else:
                label.remove()
            if cost == rank:
                break
        placed.append(best[2])


def moving_average(values, n=20):
    """The mean of the last n values at each point (fewer at the start)."""
    out, total = [], 0.0
    for i, v in enumerate(values):
        total += v
        if i >= n:
            total -= values[i - n]
        out.append(total / min(i + 1, n))
    return out


def log_bins(values, count=150):
    """Means of values over episode ranges of logarithmically growing length: (centres, means)."""
    edges = sorted({int(round(len(values) ** (k / count))) for k in range(count + 1)} | {0})
    centres, means = [], []
    for a, b in zip(edges, edges[1:]):
        if b > a:
            centres.append(((a + 1) * b) ** 0.5)
            means.append(sum(values[a:b]) / (b - a))
    return centres, means


def plot_curves(run_dir):
    rows = read_csv(os.path.join(run_dir, "episodes.csv"))
    if not rows:
        fail(f"{run_dir}/episodes.csv: no episodes")
    episodes = list(range(1, len(rows) + 1))
    # A long (distributed) run, beyond 5000 episodes: means over logarithmic bins on a
    # logarithmic episode axis (the learning happens in the first thousands, and a per-episode
    # line would be a grey wall), the reward on a symmetric log scale as in the experiments.
    long_run = len(rows) > 5000
    fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for ax, key, label in ((axes[0], "reward", "reward"), (axes[1], "steps", "steps")):
        values = [float(r[key]) for r in rows]
        if long_run:
            centres, means = log_bins(values)
            ax.plot(centres, means, color="tab:red", lw=2, marker=".", ms=3,
                    label="mean over logarithmic bins")
            ax.set_xscale("log")
            if key == "reward":
                ax.set_yscale("symlog", linthresh=10)
                label = "reward (symlog: linear within ±10)"
        else:
            ax.plot(episodes, values, color="0.75", lw=0.8, label="per episode")
            average = moving_average(values)
            ax.plot(episodes, average, color="tab:red", lw=2, label="moving average (20)")
            # The first episodes (a random walk) would flatten the rest: show from the
            # average's range, and say so.
            low, high = min(average[10:] or average), max(average[10:] or average)
            pad = 0.15 * (high - low or 1)
            ax.set_ylim(low - pad, high + pad)
            ax.text(0.01, 0.02, "axis fitted to episodes 11 on", transform=ax.transAxes,
                    ha="left", fontsize=7, color="0.4")
        ax.set_ylabel(label)
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=8, loc="upper right" if key == "steps" else "lower right")
    axes[1].set_xlabel("training episode" + (" (logarithmic)" if long_run else ""))
    config = read_config(run_dir)
    axes[0].set_title(f"{config.get('algo', '?')} on "
                      f"{os.path.basename(config.get('map_path', '?'))}, {len(rows)} episodes",
                      fontsize=10)
    save(fig, run_dir, "curves")


def plot_risk(run_dir):
    rows = read_csv(os.path.join(run_dir, "risk.csv"))
    if not rows:
        fail(f"{run_dir}/risk.csv: no rows (the algorithm has no risk table Q_e)")
    config = read_config(run_dir)
    cells = {(int(r["dx"]), int(r["dy"])): float(r["max_q"]) for r in rows}
    d = max(abs(dx) + abs(dy) for dx, dy in cells)
    grid = [[cells.get((dx, dy), float("nan")) for dx in range(-d, d + 1)]
            for dy in range(-d, d + 1)]
    fig, ax = plt.subplots(figsize=(6, 5))
    coords = list(range(-d, d + 1))
    # One square per offset (the states are discrete), contour lines over them.
    mesh = ax.pcolormesh(coords, coords, grid, shading="nearest", cmap="viridis")
    low, high = min(cells.values()), max(cells.values())
    if high > low:
        ax.contour(coords, coords, grid, levels=6, colors="k", linewidths=0.6)
    # Each square's value written in it, in units that give the largest two digits (contour
    # labels pile up where the values change over one cell, next to the robot); up to 15 × 15
    # squares, beyond that the colour bar alone.
    biggest = max(abs(low), abs(high))
    unit = 10.0 ** (math.floor(math.log10(biggest)) - 1) if biggest > 0 else 1.0
    in_squares = d <= 7
    if in_squares:
        for (dx, dy), v in cells.items():
            if (dx, dy) == (0, 0):
                continue
            dark = high > low and (v - low) / (high - low) < 0.5
            ax.text(dx, dy, "0" if v == 0 else f"{v / unit:.0f}", ha="center", va="center",
                    fontsize=6.5, color="white" if dark else "black")
    ax.plot(0, 0, "o", color="tab:red", ms=9, label="robot (offset 0, 0)")
    ax.set_xlim(-d - 0.5, d + 0.5)
    ax.set_ylim(d + 0.5, -d - 0.5)  # +Δy down the map, as in the map file
    ax.set_aspect("equal")
    ax.set_xlabel("Δx: patrolman x − robot x")
    ax.set_ylabel("Δy: patrolman y − robot y (down the map)")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"risk table of {config.get('algo', '?')} on "
                 f"{os.path.basename(config.get('map_path', '?'))}\n"
                 f"max_a Q_e by the patrolman's offset, |Δx| + |Δy| ≤ {d}", fontsize=9)
    fig.colorbar(mesh, ax=ax, label="max_a Q_e(S_e, a)" + (
        f"; in the squares in units of {unit:.0e}\n(-0: not 0, but below half a unit)"
        if in_squares else ""))
    save(fig, run_dir, "risk")


def plot_values(run_dir):
    rows = read_csv(os.path.join(run_dir, "values.csv"))
    if not rows:
        fail(f"{run_dir}/values.csv: no rows (the algorithm has no layered tables)")
    config = read_config(run_dir)
    grid_rows = map_rows(config)
    height, width = len(grid_rows), len(grid_rows[0])
    layers = sorted({int(r["layer"]) for r in rows})
    letters = sorted(ch for row in grid_rows for ch in row if "a" <= ch <= "z")
    grids = {layer: [[float("nan")] * width for _ in range(height)] for layer in layers}
    for r in rows:
        grids[int(r["layer"])][int(r["y"])][int(r["x"])] = float(r["max_q"])
    fig, axes = plt.subplots(1, len(layers), figsize=(3.2 * len(layers), 3.4), squeeze=False)
    for ax, layer in zip(axes[0], layers):
        mesh = ax.imshow(grids[layer], cmap="viridis", interpolation="nearest")
        name = f"target {letters[layer]}" if layer < len(letters) else "exit"
        ax.set_title(f"layer {layer + 1}: {name}", fontsize=9)
        for y, row in enumerate(grid_rows):
            for x, ch in enumerate(row):
                if ch == "#":
                    ax.add_patch(Rectangle((x - 0.5, y - 0.5), 1, 1, color="0.25"))
                elif ch == "E" or "a" <= ch <= "z":
                    ax.text(x, y, "E" if ch == "E" else ch, ha="center", va="center",
                            fontsize=7, color="white")
        ax.set_xticks([])
        ax.set_yticks([])
        fig.colorbar(mesh, ax=ax, fraction=0.046, pad=0.04)
    fig.suptitle(f"value maps max_a Q_i(S, ·) of {config.get('algo', '?')} on "
                 f"{os.path.basename(config.get('map_path', '?'))} (Fig. 7)", fontsize=10)
    fig.tight_layout()
    save(fig, run_dir, "values")


ALGO_STYLE = {  # one colour per algorithm in every figure
    "mndq": "tab:red", "exp1": "tab:orange", "exp2": "tab:olive", "exp3": "tab:brown",
    "qlearning_mne": "tab:purple", "dynaq": "tab:blue", "qlearning": "tab:green",
    "ddpg": "tab:gray",
}
SUITE_FIGURE = {"ablation": "Fig. 10", "scene1": "Fig. 13", "scene2": "Fig. 15"}


def plot_experiment(out_dir, smooth=10):
    # Each suite plots what it has: table2 and robustness write no curves, only seed1/ runs.
    rows = read_csv(os.path.join(out_dir, "curves.csv"))
    seed1 = os.path.join(out_dir, "seed1")
    if not rows and not os.path.isdir(seed1):
        fail(f"{out_dir}: nothing to plot (curves.csv has no rows, and there is no seed1/)")
    plots = os.path.join(out_dir, "plots")
    os.makedirs(plots, exist_ok=True)
    seeds = "?"
    try:
        with open(os.path.join(out_dir, "experiment.json")) as f:
            seeds = json.load(f).get("seeds", "?")
    except (OSError, ValueError):
        pass
    groups = {}
    for r in rows:
        groups.setdefault((r["suite"], r["map"]), {}).setdefault(r["algo"], []).append(r)
    for (suite, map_name), by_algo in groups.items():
        fig, axes = plt.subplots(1, 3, figsize=(17, 4.2))
        for ax, key, label in ((axes[0], "reward", "reward"), (axes[1], "steps", "steps"),
                               (axes[2], "collisions", "collisions")):
            for algo, series in by_algo.items():
                episodes = [int(r["episode"]) for r in series]
                mean = moving_average([float(r[f"{key}_mean"]) for r in series], smooth)
                colour = ALGO_STYLE.get(algo, None)
                ax.plot(episodes, mean, color=colour, lw=1.6, label=algo)
                if f"{key}_std" not in series[0]:
                    continue  # collisions: the mean only
                std = moving_average([float(r[f"{key}_std"]) for r in series], smooth)
                ax.fill_between(episodes, [m - s for m, s in zip(mean, std)],
                                [m + s for m, s in zip(mean, std)], color=colour, alpha=0.15,
                                lw=0)
            ax.set_xlabel("training episode")
            ax.set_ylabel(f"{label} per episode")
            ax.grid(True, lw=0.3)
        # Early episodes pay hundreds below zero, trained ones a few above: a symmetric log
        # scale shows both.
        axes[0].set_yscale("symlog", linthresh=10)
        axes[0].set_ylabel("reward per episode (symlog: linear within ±10)")
        axes[0].legend(fontsize=8, loc="best")
        fig.suptitle(f"{SUITE_FIGURE.get(suite, suite)} ({suite}): {map_name}, mean over {seeds} "
                     f"seeds ± 1 std (moving average over {smooth} episodes)", fontsize=10)
        fig.tight_layout()
        save(fig, plots, f"curves_{suite}_{map_name}")
    if not os.path.isdir(seed1):
        return
    for map_name in sorted(os.listdir(seed1)):
        algos = sorted(os.listdir(os.path.join(seed1, map_name)),
                       key=lambda a: list(ALGO_STYLE).index(a) if a in ALGO_STYLE else 99)
        for algo in algos:
            run_dir = os.path.join(seed1, map_name, algo)
            plot_trajectory(run_dir)
            if os.path.exists(os.path.join(run_dir, "values.csv")):
                plot_values(run_dir)
            if len(read_csv(os.path.join(run_dir, "risk.csv")) if os.path.exists(
                    os.path.join(run_dir, "risk.csv")) else []) > 0:
                plot_risk(run_dir)
        columns = min(4, len(algos))
        lines = (len(algos) + columns - 1) // columns
        config, _ = read_trajectory(os.path.join(seed1, map_name, algos[0]))
        rows_ = map_rows(config)
        size = max(3.2, len(rows_) * 0.2)
        fig, axes = plt.subplots(lines, columns, figsize=(columns * size, lines * (size + 0.4)),
                                 squeeze=False)
        pending = []
        for n, algo in enumerate(algos):
            config, steps = read_trajectory(os.path.join(seed1, map_name, algo))
            pending.append(draw_trajectory(axes[n // columns][n % columns], config, steps,
                                           legend=False, title=algo))
        for n in range(len(algos), lines * columns):
            axes[n // columns][n % columns].axis("off")
        fig.suptitle(f"Greedy trajectories after training, seed 1, {map_name} (Fig. 16): robot "
                     f"red, patrolman blue dashed", fontsize=10)
        fig.tight_layout(h_pad=2)  # the titles of a row clear of the axis labels above
        for p in pending:
            place_labels(p)
        save(fig, plots, f"trajectories_{map_name}")


def main(argv):
    commands = {"trajectory": plot_trajectory, "curves": plot_curves, "risk": plot_risk,
                "values": plot_values, "experiment": plot_experiment}
    if len(argv) != 3 or argv[1] not in commands:
        fail("usage: plot.py trajectory|curves|risk|values RUN_DIR, or plot.py experiment "
             "OUT_DIR")
    if not os.path.isdir(argv[2]):
        fail(f"{argv[2]}: not a folder")
    commands[argv[1]](argv[2])


if __name__ == "__main__":
    main(sys.argv)
