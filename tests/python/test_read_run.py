"""mndq.read_run: a run folder's files as dicts of numpy arrays."""
import os

import numpy as np
import pytest

import mndq


def test_a_run_folder(trained):
    run = mndq.read_run(trained[0])
    assert run["config"]["algo"] == "mndq" and run["config"]["episodes"] == 150
    ep = run["episodes"]
    assert set(ep) >= {"episode", "reward", "steps", "collisions", "targets", "success"}
    assert len(ep["episode"]) == 150 and ep["episode"].dtype == np.int64
    assert ep["reward"].dtype == np.float64
    assert run["eval"]["episodes"] == 20
    traj = run["trajectory"]
    assert traj["step"][0] == 0 and traj["event"][0] == "start"
    assert traj["robot_x"].dtype == np.int64
    assert {"dx", "dy", "state", "max_q"} <= set(run["risk"])


def test_what_is_not_a_run_folder(tmp_path):
    with pytest.raises(FileNotFoundError, match="no such folder"):
        mndq.read_run(tmp_path / "none")
    with pytest.raises(FileNotFoundError, match="no config.json"):
        mndq.read_run(tmp_path)
    (tmp_path / "config.json").write_text("{\"algo\": \"mndq\"}")
    (tmp_path / "episodes.csv").write_text("episode,reward\n1,0.5\n2\n")
    with pytest.raises(ValueError, match=r"episodes.csv:3: 1 fields, the header has 2"):
        mndq.read_run(tmp_path)
    (tmp_path / "episodes.csv").write_text("episode,reward\n1,0.5\n2,\n\n")  # a blank line
    ep = mndq.read_run(tmp_path)["episodes"]
    assert ep["episode"].tolist() == [1, 2] and np.isnan(ep["reward"][1])
    (tmp_path / "episodes.csv").write_text("episode,reward\n1,2\n")  # whole rewards: real
    assert mndq.read_run(tmp_path)["episodes"]["reward"].dtype == np.float64
    with pytest.raises(NotADirectoryError, match="a file, not a run folder"):
        mndq.read_run(tmp_path / "episodes.csv")
    (tmp_path / "risk.csv").write_bytes(b"dx,dy\n\xff\xfe,1\n")
    with pytest.raises(ValueError, match=r"risk.csv: not UTF-8"):
        mndq.read_run(tmp_path)
    (tmp_path / "risk.csv").unlink()
    (tmp_path / "eval.json").write_text("{broken")
    with pytest.raises(ValueError, match=r"eval.json:1:2: not JSON"):
        mndq.read_run(tmp_path)


def test_a_distributed_run_folder_has_its_stats(distributed):
    run = mndq.read_run(distributed)
    stats = run["stats"]
    rows = len(stats["elapsed_s"])
    assert rows >= 2 and all(len(v) == rows for v in stats.values())
    assert stats["elapsed_s"].dtype == np.float64 and stats["unix_time"].dtype == np.float64
    assert stats["table_version"].dtype == np.int64
    assert np.all(np.diff(stats["transitions_total"]) >= 0)
    assert run["episodes"]["episode"][-1] >= 2000 and "actor" in run["episodes"]
    assert mndq.load_checkpoint(os.path.join(distributed, "checkpoint.pb")).episodes_total >= 2000
