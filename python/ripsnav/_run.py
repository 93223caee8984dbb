"""read_run and render: run folders from Python (numpy only, no pandas)."""
import csv
import json
import os
import subprocess

import numpy as np

from . import _ripsnav


def _column(values):
    for kind in (np.int64, np.float64):
        try:
            return np.array([kind(v) if kind is np.float64 else int(v) for v in values], dtype=kind)
        except ValueError:
            continue
    return np.array(values, dtype=object)


def _read_csv(path):
    with open(path, newline="", encoding="utf-8-sig") as f:
        rows = [r for r in csv.reader(f) if r]
    if not rows:
        return {}
    header, body = rows[0], rows[1:]
    return {name: _column([r[k] if k < len(r) else "" for r in body]) for k, name in enumerate(header)}


def read_run(run_dir):
    """A run folder as a dict of numpy arrays: "trajectory", "steps", "pushes" and "paths" map each
    CSV column to an array (int64, float64, else str objects); "positions" is float64
    (steps, N, dim) with NaN for robots not yet inserted; "states" is (steps, N) of str;
    "summary" is summary.json; "events" the list of events.jsonl."""
    run_dir = os.fspath(run_dir)
    out = {}
    for name in ("trajectory", "steps", "pushes", "paths"):
        p = os.path.join(run_dir, name + ".csv")
        if os.path.exists(p):
            out[name] = _read_csv(p)
    with open(os.path.join(run_dir, "summary.json"), encoding="utf-8") as f:
        out["summary"] = json.load(f)
    ev = os.path.join(run_dir, "events.jsonl")
    out["events"] = []
    if os.path.exists(ev):
        with open(ev, encoding="utf-8") as f:
            out["events"] = [json.loads(line) for line in f if line.strip()]
    t = out.get("trajectory")
    if t:
        axes = [a for a in ("x", "y", "z") if a in t]
        step_ids = np.unique(t["step"])
        n = int(t["robot"].max()) + 1 if len(t["robot"]) else 0
        row = np.searchsorted(step_ids, t["step"])
        pos = np.full((len(step_ids), n, len(axes)), np.nan)
        states = np.full((len(step_ids), n), "", dtype=object)
        for k, a in enumerate(axes):
            pos[row, t["robot"], k] = t[a]
        states[row, t["robot"]] = t["state"]
        out["step_ids"] = step_ids
        out["positions"] = pos
        out["states"] = states
    return out


def render(run_dir, video=None, binary=None, **options):
    """Renders a run folder's frames (and with video, FILE.mp4 or FILE.gif) by running
    `ripsnav render` (the executable of this build, or `binary`) outside the GIL. options are
    its options with underscores: size="640x360", every=2, fps=10, view="3d", show="path,goal",
    ... (a value True passes the bare flag). Returns its stdout lines. Raises RuntimeError with
    the renderer's message when it fails."""
    exe = binary or os.path.join(_ripsnav._binary_dir, "ripsnav")
    args = [exe, "render", os.fspath(run_dir)]
    if video is not None:
        args += ["--video", os.fspath(video)]
    for key, value in options.items():
        flag = "--" + key.replace("_", "-")
        if value is True:
            args.append(flag)
        elif value is not None and value is not False:
            args += [flag, os.fspath(value) if hasattr(value, "__fspath__") else str(value)]
    p = subprocess.run(args, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError("ripsnav render failed: " + p.stderr.strip())
    return p.stdout.splitlines()
