#!/usr/bin/env python3
"""Sweeps team sizes and maps with ripsnav's Python bindings: one certified mission per
(map, N), written as sweep.csv (one row per mission: the fields of summary.json that matter for
a sweep) and, with matplotlib, sweep.png (steps to the goal against N, one line per map).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/sweep.py \\
        --robots 20,50,100 --maps thesis-free,thesis-dense --out sweep-out
"""
import argparse
import csv
import os

import ripsnav

FIELDS = ["map", "robots", "seed", "status", "steps", "makespan_s", "final_mean_distance",
          "pushes_total", "violations"]


def sweep(maps, counts, seed, max_steps):
    rows = []
    for name in maps:
        for n in counts:
            s = ripsnav.Scenario.from_dict({
                "dim": 2, "map": {"builtin": name, "seed": 1},
                "robots": {"count": n, "seed": seed}, "max_steps": max_steps})
            summary = ripsnav.Mission(s).run()
            rows.append(dict(map=name, robots=n, seed=seed,
                             **{k: summary.fields[k] for k in FIELDS[3:]}))
            print("%-14s N=%-5d %-10s %d steps" % (name, n, summary.status, summary.steps), flush=True)
    return rows


def plot(rows, path):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed (scripts/setup.sh --extras): no plot")
        return False
    fig, ax = plt.subplots(figsize=(6, 4))
    for name in dict.fromkeys(r["map"] for r in rows):
        pts = [(r["robots"], r["steps"]) for r in rows if r["map"] == name]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=name)
    ax.set_xlabel("robots N")
    ax.set_ylabel("steps")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    return True


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", default="20,50,100", help="team sizes, comma-separated")
    ap.add_argument("--maps", default="thesis-free,thesis-dense", help="built-in maps")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--max-steps", type=int, default=5000)
    ap.add_argument("--out", default="sweep-out")
    ap.add_argument("--no-plot", action="store_true")
    a = ap.parse_args()
    rows = sweep(a.maps.split(","), [int(n) for n in a.robots.split(",")], a.seed, a.max_steps)
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "sweep.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, FIELDS)
        w.writeheader()
        w.writerows(rows)
    print(os.path.join(a.out, "sweep.csv"))
    if not a.no_plot and plot(rows, os.path.join(a.out, "sweep.png")):
        print(os.path.join(a.out, "sweep.png"))


if __name__ == "__main__":
    main()
