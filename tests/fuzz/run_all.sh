#!/usr/bin/env bash
# Runs every fuzzer for SECONDS seconds (default 30) from the seed corpus in tests/fuzz/corpus,
# JOBS at a time (default 2: CI's two cores). Any crash, leak or sanitizer report fails
# (non-zero exit); each fuzzer's report is printed in fuzzer order once all have ended.
set -euo pipefail
build=$(cd "${1:?usage: run_all.sh BUILD_DIR [SECONDS] [JOBS]}" && pwd)
secs=${2:-30}
jobs=${3:-2}
here=$(cd "$(dirname "$0")" && pwd)
results=$(mktemp -d)
run_one() {
  local f=$1 name work seeds
  name=$(basename "$f")
  work=$(mktemp -d)
  seeds="$here/corpus/${name#fuzz_}"
  [[ -d $seeds ]] && cp -r "$seeds"/. "$work"/
  {
    echo "== $name (${secs}s)"
    if ! (cd "$work" && "$f" -max_total_time="$secs" -max_len=65536 -rss_limit_mb=2048 \
            -print_final_stats=1 . > "$work/log.txt" 2>&1); then
      tail -40 "$work/log.txt"
      echo "FAILED: $name (reproducer in $work)"
      touch "$results/$name.failed"
    else
      grep -E 'stat::number_of_executed_units' "$work/log.txt" || true
      rm -rf "$work"
    fi
  } > "$results/$name.out"
}
names=()
for f in "$build"/bin/fuzz_*; do
  while (( $(jobs -rp | wc -l) >= jobs )); do wait -n || true; done
  names+=("$(basename "$f")")
  run_one "$f" &
done
wait
status=0
for name in "${names[@]}"; do
  cat "$results/$name.out"
  [[ -e $results/$name.failed ]] && status=1
done
rm -rf "$results"
exit $status
