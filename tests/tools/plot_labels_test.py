#!/usr/bin/python3
"""tools/plot.py's trajectory labels: none overlaps another, none leaves the axes.

Draws the fixture's trajectories and a crowded one made here (every key step within two cells
of the others, on a map whose middle is obstacles) the way plot.py does, then checks the
window extents of every key-step label. Also: the curves of a long (distributed) run are drawn
as logarithmic bins."""
import itertools
import json
import os
import shutil
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tools"))
import plot  # noqa: E402

FIXTURE = os.path.join(HERE, "fixtures", "experiment", "seed1", "scene2_10x10")

CROWDED_MAP = """R....
.a.b.
.###.
.c.d.
....E
"""


def crowded_steps():
    """The robot collects a, b, c, d (each two cells from the next) and reaches the exit;
    the patrolman follows one cell behind and catches it three times."""
    path = [(0, 0), (1, 0), (1, 1), (2, 1), (3, 1), (4, 1), (4, 2), (4, 3), (3, 3), (2, 3),
            (1, 3), (1, 4), (2, 4), (3, 4), (4, 4)]
    events = {2: "target:a", 4: "target:b", 5: "caught", 6: "caught", 8: "target:d",
              9: "caught", 10: "target:c", 14: "success"}
    steps = []
    for n, (x, y) in enumerate(path):
        px, py = path[max(0, n - 1)]
        steps.append({"step": str(n), "robot_x": str(x), "robot_y": str(y), "patrol_x": str(px),
                      "patrol_y": str(py), "event": events.get(n, "-" if n else "start")})
    return steps


def label_boxes(ax):
    renderer = ax.figure.canvas.get_renderer()
    return [(t.get_text(), t.get_window_extent(renderer)) for t in ax.texts
            if hasattr(t, "xyann")]  # annotations: the key-step labels


class PlotLabelsTest(unittest.TestCase):
    def check(self, name, fig, axes):
        for ax in axes:
            frame = ax.get_window_extent(ax.figure.canvas.get_renderer())
            boxes = label_boxes(ax)
            self.assertGreater(len(boxes), 0, name)
            for (ta, a), (tb, b) in itertools.combinations(boxes, 2):
                self.assertFalse(a.overlaps(b), f"{name}: '{ta}' overlaps '{tb}'")
            for t, box in boxes:
                self.assertTrue(frame.x0 <= box.x0 and box.x1 <= frame.x1 and
                                frame.y0 <= box.y0 and box.y1 <= frame.y1,
                                f"{name}: '{t}' leaves the axes")
        plot.plt.close(fig)

    def draw(self, cases, columns):
        fig, axes = plot.plt.subplots(1, columns, figsize=(columns * 3.2, 3.6), squeeze=False)
        pending = [plot.draw_trajectory(ax, config, steps, legend=False, title=name)
                   for ax, (name, config, steps) in zip(axes[0], cases)]
        fig.tight_layout(h_pad=2)
        for p in pending:
            plot.place_labels(p)
        return fig, list(axes[0])

    def test_fixture_trajectories_alone_and_side_by_side(self):
        cases = []
        for algo in sorted(os.listdir(FIXTURE)):
            config, steps = plot.read_trajectory(os.path.join(FIXTURE, algo))
            cases.append((algo, config, steps))
            fig, ax = plot.plt.subplots(figsize=(5, 5))
            plot.place_labels(plot.draw_trajectory(ax, config, steps, legend=True))
            self.check(algo, fig, [ax])
        self.check("side by side", *self.draw(cases, len(cases)))

    def test_crowded_key_steps(self):
        with open(os.path.join(FIXTURE, "mndq", "config.json")) as f:
            config = json.load(f)
        config["map_text"] = CROWDED_MAP
        steps = crowded_steps()
        # 4 targets, 3 catches and the end: 8 robot labels and 8 patrolman labels in 5×5 cells.
        self.check("crowded", *self.draw([("crowded", config, steps)] * 2, 2))


class LongRunCurvesTest(unittest.TestCase):
    def test_bins_cover_every_episode_once(self):
        values = list(range(1, 6001))
        centres, means = plot.log_bins(values)
        self.assertGreater(len(means), 50)
        self.assertEqual(centres, sorted(centres))
        self.assertLess(means[0], 2)  # the first episodes alone
        self.assertGreater(means[-1], 5000)  # the last bin: late episodes only

    def test_a_long_run_renders(self):
        run = tempfile.mkdtemp()
        try:
            shutil.copy(os.path.join(FIXTURE, "mndq", "config.json"), run)
            with open(os.path.join(run, "episodes.csv"), "w") as f:
                f.write("episode,reward,steps,collisions,targets,success\n")
                for e in range(1, 8001):
                    f.write(f"{e},{-1000 if e < 50 else 4},{400 if e < 50 else 33},0,3,1\n")
            plot.plot_curves(run)
            self.assertGreater(os.path.getsize(os.path.join(run, "curves.png")), 1000)
        finally:
            shutil.rmtree(run)


if __name__ == "__main__":
    unittest.main()
