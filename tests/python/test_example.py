"""docs/python_example.py as docs/python.md runs it: a generated map, a run with the learner,
the example on its checkpoint (figures printed, the value maps plotted)."""
import os
import subprocess

from conftest import ROOT, run


def test_the_docs_example(tmp_path):
    m = str(tmp_path / "gen16.txt")
    run(["mndq_mapgen", "--width=16", "--height=16", "--targets=3", "--seed=7", "--out=" + m])
    out = str(tmp_path / "py")
    run(["mndq_train", "--map=" + m, "--actors=1", "--episodes=150", "--eval_episodes=10",
         "--out=" + out])
    png = str(tmp_path / "values.png")
    r = subprocess.run(
        ["/usr/bin/python3", os.path.join(ROOT, "docs", "python_example.py"),
         os.path.join(out, "checkpoint.pb"), "--episodes=20", "--out=" + png],
        capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "greedy evaluation in C++, 20 episodes" in r.stdout
    assert "the same from Python" in r.stdout and "wrote " + png in r.stdout
    with open(png, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    # The two evaluations are the same episodes: the same figures.
    cpp = r.stdout.split("greedy evaluation in C++, 20 episodes: ")[1].splitlines()[0]
    py = r.stdout.split("the same from Python, episode by episode: ")[1].splitlines()[0]
    assert cpp == py, r.stdout

    bad = tmp_path / "bad.pb"
    bad.write_bytes(b"nothing")
    r = subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "docs", "python_example.py"),
                        str(bad)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 1 and "bad.pb" in r.stderr, r.stderr
