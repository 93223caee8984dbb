#!/usr/bin/env python3
"""The Python cost per mission step: two identical missions (same scenario and seed, so the same
steps) stepped in turn, one through Mission.step() plus reading .positions and the step's move
arrays, the other through the C++ step alone (no Python result). Prints the median per-step wall
time of each and the median of the per-step ratios (interleaving cancels machine load drift).

    PYTHONPATH=build/python /usr/bin/python3 bench/python_overhead.py --robots 1000 --steps 60
"""
import argparse
import statistics
import time

import ripsnav


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=60)
    ap.add_argument("--map", default="thesis-free")
    ap.add_argument("--no-certify", action="store_true", help="as ripsnav run --no-certify")
    a = ap.parse_args()
    s = ripsnav.Scenario.from_dict({"dim": 2, "map": {"builtin": a.map, "seed": 1},
                                    "robots": {"count": a.robots, "seed": 1},
                                    "max_steps": a.steps})
    py = ripsnav.Mission(s, certify=not a.no_certify)
    native = ripsnav.Mission(s, certify=not a.no_certify)
    t_py, t_cpp = [], []
    for _ in range(a.steps):
        t0 = time.perf_counter()
        r = py.step()
        _ = (py.positions, r.move_robot, r.move_from, r.move_to, r.t_start, r.t_end, r.metrics)
        t1 = time.perf_counter()
        native._m._step_native()
        t2 = time.perf_counter()
        if not r.recorded:
            break
        t_py.append(t1 - t0)
        t_cpp.append(t2 - t1)
    assert (py.positions == native.positions).all()  # the same missions
    ratios = [p / c for p, c in zip(t_py, t_cpp)]
    print("robots %d, %d steps, certify %s" % (a.robots, len(t_py), not a.no_certify))
    print("median step: C++ %.3f ms, through Python %.3f ms" %
          (1e3 * statistics.median(t_cpp), 1e3 * statistics.median(t_py)))
    print("Python overhead per step (median of ratios): %+.2f %%" % (100 * (statistics.median(ratios) - 1)))


if __name__ == "__main__":
    main()
