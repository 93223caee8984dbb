#!/usr/bin/env bash
# same_outputs_run.sh BIN OUT: a set of missions whose outputs a refactoring must not change
# (default, lossy decentralized, DDS, fail/insert/goal events, 3D, the fig6.2 grid), run with the
# ripsnav binary BIN into OUT. Compare two such folders with same_outputs_compare.sh.
set -u
B=$1; O=$2; rm -rf "$O"; mkdir -p "$O"
S=$(cd "$(dirname "$0")/.." && pwd)
cat > "$O/events.yaml" <<'Y'
dim: 2
map: {builtin: thesis-sparse, seed: 1}
radius: 10
delta: 1.5
robots: {count: 25, radius: 1.0, start: [0, 0], seed: 3}
goal: {position: [0, 70], radius: auto}
heuristic: geodesic
max_steps: 400
events:
  - fail: {step: 5, count: 2}
  - insert: {step: 12, count: 3}
  - goal: {step: 30, position: [40, 60]}
Y
export OMP_NUM_THREADS=2
$B run --quiet --progress never --out "$O/default" >/dev/null 2>"$O/default.err"
$B run --quiet --progress never --mode decentralized --max-steps 60 --loss 0.1 --dup 0.05 --out "$O/dec" >/dev/null 2>"$O/dec.err"
$B run --quiet --progress never --mode dds --robots 12 --max-steps 25 --dds-domain 77 --out "$O/dds" >/dev/null 2>"$O/dds.err"
$B run "$O/events.yaml" --quiet --progress never --out "$O/events" >/dev/null 2>"$O/events.err"
$B run $S/maps/presets/3d-window.yaml --quiet --progress never --max-steps 60 --out "$O/w3d" >/dev/null 2>"$O/w3d.err"
$B bench fig6.2 --jobs 2 --out "$O/fig62" >/dev/null 2>"$O/fig62.err"
echo "done: $O"
