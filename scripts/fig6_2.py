#!/usr/bin/python3
"""Draws the thesis's Fig. 6.2 from `ripsnav bench fig6.2`'s summary.csv.

    /usr/bin/python3 scripts/fig6_2.py SUMMARY_CSV OUT_PNG

Four panels (2 x 2) against the number of robots N, one line per map with sample-std error bars:
messages per robot per step (filled by `--mode decentralized`; a centralized summary has that
column empty and the panel says "centralized: no messages"), computation time per step, steps to
goal, and the makespan ratio (makespan over its lower bound, missions that reached the goal; a
dashed line marks the bound, 1). A summary without the makespan columns leaves that panel "no
data". Needs Debian's python3-matplotlib (Agg backend, no display). Exit 3 (after one stderr note)
when matplotlib is missing, so that `ripsnav bench` can tell that apart from a failure.
"""
import csv
import sys


def number(text):
    return float(text) if text not in ("", None) else None


def main(argv):
    if len(argv) != 3:
        print("usage: fig6_2.py SUMMARY_CSV OUT_PNG", file=sys.stderr)
        return 2
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("bench: note: matplotlib is missing (apt-get install python3-matplotlib); "
              f"{argv[2]} not drawn", file=sys.stderr)
        return 3

    # Maps in file order (the order given to bench), N ascending within each.
    series = {}
    with open(argv[1], newline="") as f:
        for row in csv.DictReader(f):
            series.setdefault(row["map"], []).append(row)
    for rows in series.values():
        rows.sort(key=lambda r: int(r["robots"]))

    panels = [
        ("messages_per_robot_per_step", "messages per robot per step"),
        ("compute_ms_per_step", "computation time per step [ms]"),
        ("steps", "steps to goal"),
        ("makespan_ratio", "makespan / lower bound"),
    ]
    all_n = sorted({int(r["robots"]) for rows in series.values() for r in rows})
    fig, axes = plt.subplots(2, 2, figsize=(12, 9))
    for ax, (quantity, label) in zip(axes.flat, panels):
        drawn = False
        for name, rows in series.items():
            pts = [(int(r["robots"]), number(r.get(quantity + "_mean")),
                    number(r.get(quantity + "_std"))) for r in rows]
            pts = [(n, m, s or 0.0) for n, m, s in pts if m is not None]
            if not pts:
                continue
            ns, means, stds = zip(*pts)
            ax.errorbar(ns, means, yerr=stds, marker="o", capsize=3, label=name)
            drawn = True
        ax.set_xlabel("number of robots N")
        ax.set_xticks(all_n)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        if drawn:
            if quantity == "makespan_ratio":
                ax.axhline(1.0, color="gray", linestyle="--", linewidth=1)
            ax.legend()
        elif quantity.startswith("messages"):
            # Centralized missions exchange no messages: say so instead of an empty plot.
            ax.text(0.5, 0.5, "centralized: no messages", ha="center", va="center",
                    transform=ax.transAxes)
            ax.set_yticks([])
        else:
            ax.text(0.5, 0.5, "no data", ha="center", va="center", transform=ax.transAxes)
    fig.suptitle("ripsnav bench fig6.2")
    fig.tight_layout()
    fig.savefig(argv[2], dpi=100)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
