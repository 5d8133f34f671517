"""Shared fixtures of the Python module's tests (ctest's python_test: /usr/bin/python3 -m pytest
tests/python with PYTHONPATH=build/python and MNDQ_BINARY_DIR=build)."""
import os
import subprocess

import pytest

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
MAPS = os.path.join(ROOT, "deploy", "maps")
BIN = os.path.join(os.environ.get("MNDQ_BINARY_DIR", os.path.join(ROOT, "build")), "bin")


def map_path(name):
    return os.path.join(MAPS, name)


def run(args, **kwargs):
    """A project binary from build/bin; fails the test with its output when it fails."""
    r = subprocess.run([os.path.join(BIN, args[0])] + args[1:], capture_output=True, text=True,
                       timeout=300, **kwargs)
    assert r.returncode == 0, f"{' '.join(args)}: exit {r.returncode}\n{r.stdout}\n{r.stderr}"
    return r


@pytest.fixture(scope="session")
def trained(tmp_path_factory):
    """A run of mndq_train with the learner and one actor (it writes checkpoint.pb) on
    scene2_10x10, and mndq_eval's evaluation of its checkpoint: (run folder, eval folder)."""
    base = tmp_path_factory.mktemp("trained")
    run_dir = str(base / "run")
    run(["mndq_train", "--map=" + map_path("scene2_10x10.txt"), "--actors=1",
         "--transport=inproc", "--episodes=150", "--eval_episodes=20", "--seed=3",
         "--out=" + run_dir])
    eval_dir = str(base / "eval")
    run(["mndq_eval", "--checkpoint=" + os.path.join(run_dir, "checkpoint.pb"),
         "--episodes=25", "--out=" + eval_dir])
    return run_dir, eval_dir


@pytest.fixture(scope="session")
def distributed(tmp_path_factory):
    """A run of mndq_learner and one mndq_actor over DDS on loopback (their own configuration:
    deploy/cyclonedds.xml, a domain away from the other tests'), to its --max_episodes: the run
    folder, with stats.csv. Kills only what it started."""
    out = str(tmp_path_factory.mktemp("distributed") / "run")
    domain = 220 + os.getpid() % 10
    run_id = f"pytest-{os.getpid()}"
    common = [f"--run_id={run_id}", f"--dds_domain={domain}"]
    learner = subprocess.Popen(
        [os.path.join(BIN, "mndq_learner"), *common, "--map=" + map_path("scene2_10x10.txt"),
         "--max_episodes=2000", "--stats_interval_ms=10", "--out=" + out],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    actor = subprocess.Popen([os.path.join(BIN, "mndq_actor"), *common, "--actor_id=0"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        output, _ = learner.communicate(timeout=120)
        assert learner.returncode == 0, output
        actor.wait(timeout=30)
    finally:
        for p in (learner, actor):
            if p.poll() is None:
                p.kill()
                p.wait()
    return out
