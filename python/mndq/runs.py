"""A run folder as numpy (docs/python.md): read_run."""
import csv
import json
import os
import re

import numpy as np


# Columns of real numbers whatever their values look like (a reward column of a run whose
# rewards happen to be whole is still float64): rewards, values, rates, means, seconds.
_REAL = re.compile(r"reward|max_q|rate|^mean_|_s$|time")


def _column(name, values):
    """A CSV column as int64 (counts), float64 (empty cells NaN) or str, whichever holds every
    value."""
    if not _REAL.search(name):
        try:
            return np.array([int(v) for v in values], dtype=np.int64)
        except ValueError:
            pass
    try:
        return np.array([float(v) if v != "" else np.nan for v in values], dtype=np.float64)
    except ValueError:
        return np.array(values, dtype=str)


def read_csv(path):
    """A CSV file with a header line as {column: numpy array}; ValueError naming the file and
    line of a row whose field count is not the header's."""
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = [row for row in csv.reader(f) if row]  # blank lines (a trailing one) skipped
    except UnicodeDecodeError as e:
        raise ValueError(f"{path}: not UTF-8 text ({e.reason} at byte {e.start})") from None
    if not rows:
        raise ValueError(f"{path}: empty (no header line)")
    header = rows[0]
    for number, row in enumerate(rows[1:], 2):
        if len(row) != len(header):
            raise ValueError(f"{path}:{number}: {len(row)} fields, the header has {len(header)}")
    return {name: _column(name, [row[i] for row in rows[1:]])
            for i, name in enumerate(header)}


def _read_json(path):
    with open(path, encoding="utf-8") as f:
        try:
            return json.load(f)
        except json.JSONDecodeError as e:
            raise ValueError(f"{path}:{e.lineno}:{e.colno}: not JSON: {e.msg}") from None
        except UnicodeDecodeError as e:
            raise ValueError(f"{path}: not UTF-8 text ({e.reason} at byte {e.start})") from None


def read_run(run_dir):
    """The files of a run folder (docs/training.md "Run files", docs/distributed.md): each
    *.json as a dict and each *.csv as {column: numpy array}, keyed by the file's name without
    its extension ("config", "episodes", "stats", "eval", "trajectory", "risk", "values", ...).
    A folder without config.json is no run folder: FileNotFoundError."""
    run_dir = os.fspath(run_dir)
    if os.path.isfile(run_dir):
        raise NotADirectoryError(f"{run_dir}: a file, not a run folder")
    if not os.path.isdir(run_dir):
        raise FileNotFoundError(f"{run_dir}: no such folder")
    if not os.path.isfile(os.path.join(run_dir, "config.json")):
        raise FileNotFoundError(f"{run_dir}: not a run folder (no config.json)")
    run = {}
    for name in sorted(os.listdir(run_dir)):
        path = os.path.join(run_dir, name)
        stem, ext = os.path.splitext(name)
        if not os.path.isfile(path):
            continue
        if ext == ".json":
            run[stem] = _read_json(path)
        elif ext == ".csv":
            run[stem] = read_csv(path)
    return run
