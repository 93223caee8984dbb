#!/usr/bin/env bash
# Runs every fuzzer for SECONDS seconds (default 30) from the seed corpus in tests/fuzz/corpus.
# Any crash, leak or sanitizer report fails (non-zero exit).
set -euo pipefail
build=$(cd "${1:?usage: run_all.sh BUILD_DIR [SECONDS]}" && pwd)
secs=${2:-30}
here=$(cd "$(dirname "$0")" && pwd)
status=0
for f in "$build"/bin/fuzz_*; do
  name=$(basename "$f")
  work=$(mktemp -d)
  seeds="$here/corpus/${name#fuzz_}"
  [[ -d $seeds ]] && cp -r "$seeds"/. "$work"/
  echo "== $name (${secs}s)"
  if ! (cd "$work" && "$f" -max_total_time="$secs" -max_len=65536 -rss_limit_mb=2048 \
          -print_final_stats=1 . > "$work/log.txt" 2>&1); then
    tail -40 "$work/log.txt"
    echo "FAILED: $name (reproducer in $work)"
    status=1
  else
    grep -E 'stat::number_of_executed_units' "$work/log.txt" || true
    rm -rf "$work"
  fi
done
exit $status
