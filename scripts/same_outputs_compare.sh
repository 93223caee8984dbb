#!/usr/bin/env bash
# same_outputs_compare.sh A B: compares two same_outputs_run.sh folders; prints IDENTICAL or the
# files that differ. Timing columns are dropped everywhere; in DDS mode the
# message counts too (real DDS traffic depends on wall-clock timing; positions do not).
A=$1; B=$2; bad=0
strip() { python3 - "$1" "$2" <<'P'
import csv,sys
r=list(csv.reader(open(sys.argv[1]))); dds=sys.argv[2]=='dds'
h=r[0]
drop={i for i,c in enumerate(h) if c in ('compute_ms','certify_ms','compute_ms_total','compute_ms_per_step','certify_ms_total') or (dds and (c.startswith('messages') or c.startswith('converge')))}
for row in r: print(','.join(c for i,c in enumerate(row) if i not in drop))
P
}
for d in default dec dds events w3d; do
  for f in trajectory.csv paths.csv; do
    cmp -s "$A/$d/$f" "$B/$d/$f" || { echo "DIFF $d/$f"; bad=1; }
  done
  diff <(strip "$A/$d/steps.csv" $d) <(strip "$B/$d/steps.csv" $d) >/dev/null || { echo "DIFF $d/steps.csv"; bad=1; }
  diff <(grep -v '"event":"cancelled"' "$A/$d/events.jsonl") <(grep -v '"event":"cancelled"' "$B/$d/events.jsonl") >/dev/null || { echo "DIFF $d/events.jsonl"; bad=1; }
  [ $d = dds ] && continue
  diff <(grep -v '_ms\|"version"' "$A/$d/summary.json") <(grep -v '_ms\|"version"' "$B/$d/summary.json") >/dev/null || { echo "DIFF $d/summary.json"; bad=1; }
done
diff <(strip "$A/fig62/results.csv" x | sort) <(strip "$B/fig62/results.csv" x | sort) >/dev/null || { echo "DIFF fig62/results.csv"; bad=1; }
[ $bad = 0 ] && echo "IDENTICAL"
