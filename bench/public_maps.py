#!/usr/bin/env python3
"""Missions on the public MovingAI maps (issue 18): each map gets its start at the free cell
farthest from any blocked cell and its goal at the farthest cell along the free space that is
at least half as open, then `ripsnav run` (certified) with 35 and 100 robots.

  python3 bench/public_maps.py --data ../shared/data/movingai --out bench-out/public

Prints one row per mission (status, steps, violations, makespan ratio, goal radius) and writes
OUT/results.csv. Exit 1 on a violation or a mission that fails to run.
"""
import argparse
import collections
import csv
import json
import math
import os
import subprocess
import sys

# Units per cell: the small maps are scaled so that a one-cell gap is 4 r wide (r = 1, R = 10).
RESOLUTION = {"arena": 4, "lak105d": 4, "random-32-32-10": 4, "random-64-64-20": 4, "den520d": 1}


def read_rows(path):
    lines = open(path, encoding="utf-8-sig").read().split("\n")
    at = [k for k, line in enumerate(lines) if line.strip() == "map"][0]
    return [line for line in lines[at + 1:] if line.strip()]


def start_and_goal(rows, res):
    h, w = len(rows), len(rows[0])

    def free(x, y):
        return 0 <= x < w and 0 <= y < h and rows[h - 1 - y][x] in ".G"

    # Chebyshev distance in cells to the nearest blocked cell or the outside.
    clear, queue = {}, collections.deque()
    for y in range(-1, h + 1):
        for x in range(-1, w + 1):
            if not free(x, y):
                clear[(x, y)] = 0
                queue.append((x, y))
    while queue:
        p = queue.popleft()
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                n = (p[0] + dx, p[1] + dy)
                if free(*n) and n not in clear:
                    clear[n] = clear[p] + 1
                    queue.append(n)
    best = max((v, -x, -y) for (x, y), v in clear.items() if free(x, y))
    start = (-best[1], -best[2])
    need = max(1, math.ceil(1.5 / res))  # a body of radius 1 fits at the cell's centre
    dist, queue = {start: 0}, collections.deque([start])
    while queue:
        p = queue.popleft()
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            n = (p[0] + dx, p[1] + dy)
            if free(*n) and n not in dist and clear[n] >= need:
                dist[n] = dist[p] + 1
                queue.append(n)
    floor = max(need, clear[start] // 2)
    goal = max((d, clear[p], p) for p, d in dist.items() if clear[p] >= floor)[2]
    centre = lambda c: [(c[0] + 0.5) * res, (c[1] + 0.5) * res]
    return centre(start), centre(goal)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", default=os.path.join(os.path.dirname(__file__), "../../shared/data/movingai"))
    ap.add_argument("--ripsnav", default="build/bin/ripsnav")
    ap.add_argument("--robots", default="35,100")
    ap.add_argument("--out", default="bench-out/public")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows_out, bad = [], False
    for name, res in RESOLUTION.items():
        path = os.path.abspath(os.path.join(a.data, name + ".map"))
        if not os.path.exists(path):
            print(f"{name}: {path} not found, skipped", file=sys.stderr)
            continue
        start, goal = start_and_goal(read_rows(path), res)
        for n in (int(v) for v in a.robots.split(",")):
            tag = f"{name}_{n}"
            yaml = os.path.join(a.out, tag + ".yaml")
            with open(yaml, "w") as f:
                f.write(f"dim: 2\nmap: {{file: {path}, resolution: {res}, origin: [0, 0]}}\n"
                        f"radius: 10\ndelta: 1.5\n"
                        f"robots: {{count: {n}, radius: 1.0, start: {start}, seed: 1, density: 8}}\n"
                        f"goal: {{position: {goal}, radius: auto}}\nheuristic: geodesic\nmax_steps: 3000\n")
            run = os.path.join(a.out, tag)
            p = subprocess.run([a.ripsnav, "run", yaml, "--out", run], capture_output=True, text=True)
            if p.returncode not in (0, 1):
                print(f"{tag}: ripsnav run failed ({p.returncode}): {p.stderr.strip()}", file=sys.stderr)
                bad = True
                continue
            s = json.load(open(os.path.join(run, "summary.json")))
            bad |= s["violations"] != 0
            row = [name, n, s["status"], s["steps"], s["violations"],
                   round(s.get("makespan_ratio") or 0, 2), round(s["goal_radius"], 1)]
            rows_out.append(row)
            print("%-16s %4d  %-10s %5d steps  %d violations  makespan ratio %5.2f  goal radius %6.1f" % tuple(row))
    with open(os.path.join(a.out, "results.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["map", "robots", "status", "steps", "violations", "makespan_ratio", "goal_radius"])
        w.writerows(rows_out)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
