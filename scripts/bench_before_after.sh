#!/usr/bin/env bash
# bench_before_after.sh BEFORE AFTER [FILTER] [ROUNDS]: runs two builds' bench binaries back to
# back (BEFORE, AFTER, BEFORE, AFTER, ...; 3 repetitions each) and prints the median real time of
# every benchmark per build (the median over the rounds of the repetitions' medians) and the ratio.
# The machine is noisy: compare only within one run of this script.
set -euo pipefail
before=$1; after=$2; filter=${3:-'PlannerStep|Certify|DecentralizedStep'}; rounds=${4:-2}
out=$(mktemp -d)
for r in $(seq 1 "$rounds"); do
  for w in before after; do
    bin=$before; [[ $w == after ]] && bin=$after
    "$bin" --benchmark_filter="$filter" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
      --benchmark_format=json > "$out/$w-$r.json" 2>/dev/null
  done
done
python3 - "$out" "$rounds" <<'P'
import json, statistics, sys
out, rounds = sys.argv[1], int(sys.argv[2])
med = {"before": {}, "after": {}}
for w in med:
    for r in range(1, rounds + 1):
        for b in json.load(open(f"{out}/{w}-{r}.json"))["benchmarks"]:
            if b.get("aggregate_name") == "median":
                med[w].setdefault(b["run_name"], []).append(b["real_time"])
print(f"{'benchmark':58} {'before ms':>10} {'after ms':>10} {'after/before':>12}")
for name in med["before"]:
    if name not in med["after"]: continue
    a, b = statistics.median(med["before"][name]), statistics.median(med["after"][name])
    print(f"{name:58} {a:10.3f} {b:10.3f} {b / a:12.3f}")
P
rm -rf "$out"
