#!/usr/bin/env bash
# Alternated timings of two tumble binaries on `tumble bench` (by default its two benchmark
# cases): ROUNDS rounds, OLD then NEW in odd rounds and NEW then OLD in even ones, every line of
# each run prefixed with the round and "old"/"new"; then, per case, the median over rounds of
# the per-round ratio new/old of the ns per particle-step, with the range of the ratios.
#
#   bench/alternate.sh OLD NEW ROUNDS [tumble bench options...]
#   bench/alternate.sh target-old/release/tumble target/release/tumble 10 --threads 1
set -euo pipefail
old=$1; new=$2; rounds=$3; shift 3
cd "$(dirname "$0")/.."
out=$(mktemp)
for r in $(seq 1 "$rounds"); do
  if [ $((r % 2)) -eq 1 ]; then order=("$old" "$new"); else order=("$new" "$old"); fi
  for b in "${order[@]}"; do
    tag=$([ "$b" = "$old" ] && echo old || echo new)
    # tumble bench prints each case as it goes and again in its summary: keep the summary.
    "$b" bench "$@" 2>/dev/null | grep -E "\.toml" | tail -n 2 | sed "s/^/$r $tag /" | tee -a "$out"
  done
done
python3 - "$out" <<'PY'
import statistics, sys
runs = {}
for line in open(sys.argv[1]):
    f = line.split()
    runs.setdefault((f[2], f[3], int(f[0])), {})[f[1]] = float(f[7])  # ns/p-s
cases = sorted({(c, t) for c, t, _ in runs})
for case, threads in cases:
    ratios = [v["new"] / v["old"] for (c, t, _), v in sorted(runs.items())
              if (c, t) == (case, threads) and "new" in v and "old" in v]
    print(f"{case} threads {threads}: median new/old {statistics.median(ratios):.4f} "
          f"over {len(ratios)} rounds ({min(ratios):.3f}-{max(ratios):.3f})")
PY
rm -f "$out"
