#!/usr/bin/env bash
# Alternated wall-clock of two tumble binaries on `tumble run` of the two benchmark cases (the
# whole run loop: plug-ins, outputs, the time series; no checkpoints), where `tumble bench`
# times the step alone: ROUNDS rounds, OLD then NEW in odd rounds and NEW then OLD in even
# ones; then, per case, the median over rounds of the per-round ratio new/old of the seconds,
# with the range of the ratios.
#
#   bench/run-loop-cost.sh OLD NEW ROUNDS [THREADS]      (default THREADS = 1)
set -euo pipefail
old=$(realpath "$1"); new=$(realpath "$2"); rounds=$3; threads=${4:-1}
cd "$(dirname "$0")/.."
cases=(cases/bench/xu2010-20rpm-settled.toml cases/bench/xu2010-mesh-20rpm-settled.toml)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
out="$work/times"
for r in $(seq 1 "$rounds"); do
  if [ $((r % 2)) -eq 1 ]; then order=("$old" "$new"); else order=("$new" "$old"); fi
  for c in "${cases[@]}"; do
    for b in "${order[@]}"; do
      tag=$([ "$b" = "$old" ] && echo old || echo new)
      start=$(date +%s.%N)
      "$b" run "$c" --out "$work/run" --overwrite --quiet --threads "$threads" --checkpoint-every 0 > /dev/null
      end=$(date +%s.%N)
      echo "$r $tag $c $(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.3f", b - a }')" | tee -a "$out"
    done
  done
done
python3 - "$out" <<'PY'
import statistics, sys
runs = {}
for line in open(sys.argv[1]):
    r, tag, case, s = line.split()
    runs.setdefault((case, int(r)), {})[tag] = float(s)
for case in sorted({c for c, _ in runs}):
    ratios = [v["new"] / v["old"] for (c, _), v in sorted(runs.items()) if c == case and len(v) == 2]
    print(f"{case}: new/old median {statistics.median(ratios):.3f} "
          f"(range {min(ratios):.3f}-{max(ratios):.3f}, {len(ratios)} rounds)")
PY
