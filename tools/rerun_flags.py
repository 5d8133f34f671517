#!/usr/bin/python3
"""The flags that run a run again, from its config.json (docs/training.md "Running a run again").

  tools/rerun_flags.py runs/r1/config.json OUT_DIR
  build/bin/mndq_train --flagfile=OUT_DIR/run.flags          # a run of mndq_train
  build/bin/mndq_learner --flagfile=OUT_DIR/run.flags        # a distributed run's learner

Writes OUT_DIR/map.txt (the map as the run had it: config.json's map_text, whatever became of
the file since) and OUT_DIR/run.flags (gflags' flagfile: one --name=value a line) with the
algorithm, seed, episodes and every parameter; for a distributed run (config.json's settings)
the learner's flags, its run id and DDS domain included, and --out=OUT_DIR/run (never the
run it repeats). Flags given after --flagfile on the command line override the file's
(another --seed, --out).
"""
import json
import os
import sys

# mndq_train's run flags that config.json holds under the same names (common/cli/run_flags.cc).
SINGLE = ("algo", "seed", "eval_episodes")
SETTINGS = ("run_id", "dds_domain", "broadcast_interval_ms", "stats_interval_ms",
            "checkpoint_interval_s")


def fail(message):
    print(f"rerun_flags.py: {message}", file=sys.stderr)
    sys.exit(2)


def main(argv):
    if len(argv) != 3:
        fail("usage: rerun_flags.py CONFIG_JSON OUT_DIR")
    try:
        with open(argv[1]) as f:
            config = json.load(f)
    except OSError as e:
        fail(f"{argv[1]}: {e.strerror}")
    except ValueError as e:
        fail(f"{argv[1]}: not JSON ({e})")
    if not isinstance(config, dict) or "map_text" not in config or "params" not in config:
        fail(f"{argv[1]}: not a run's config.json (no map_text or params)")
    out = argv[2]
    os.makedirs(out, exist_ok=True)
    map_path = os.path.abspath(os.path.join(out, "map.txt"))
    with open(map_path, "w") as f:
        f.write(config["map_text"])
    # Into OUT_DIR/run: never over the run it repeats (a learner's default is runs/<run id>).
    flags = [f"--map={map_path}", f"--out={os.path.abspath(os.path.join(out, 'run'))}"]
    flags += [f"--{k}={config[k]}" for k in SINGLE if k in config]
    settings = config.get("settings") or {}
    if settings.get("run_id"):
        flags.append(f"--max_episodes={config.get('episodes', 1000)}")
        if config.get("max_seconds"):
            flags.append(f"--max_seconds={config['max_seconds']}")
        flags += [f"--{k}={settings[k]}" for k in SETTINGS if k in settings]
    else:
        flags.append(f"--episodes={config.get('episodes', 300)}")
        if config.get("actors"):
            flags.append(f"--actors={config['actors']}")
            if config.get("transport") not in (None, "", "none"):
                flags.append(f"--transport={config['transport']}")
            if config.get("lockstep"):
                flags.append("--lockstep")
    for name, value in config["params"].items():
        if name == "ddpg":
            flags += [f"--ddpg_{k}={str(v).lower() if isinstance(v, bool) else v}"
                      for k, v in value.items()]
        elif name == "patrolman" and not value:
            flags.append("--patrolman=scripted")  # configurations before the flag: scripted
        else:
            flags.append(f"--{name}={str(value).lower() if isinstance(value, bool) else value}")
    with open(os.path.join(out, "run.flags"), "w") as f:
        f.write(f"# from {argv[1]}: tools/rerun_flags.py\n" + "\n".join(flags) + "\n")
    print(os.path.join(out, "run.flags"))


if __name__ == "__main__":
    main(sys.argv)
