#!/usr/bin/env bash
# What automatic checkpoints cost (issue 27): each case run by `tumble run` with
# --checkpoint-every 0 and with --checkpoint-every WHEN (default auto), alternated (off then on
# in odd rounds, on then off in even ones). Prints each run's wall time and its own account of
# the checkpoints ("N checkpoints in S s (P% of the run)"), then per case the median over rounds
# of the ratio on/off of the wall times, with their range.
#
#   bench/checkpoint-cost.sh BINARY [ROUNDS] [WHEN] [THREADS]   (default 3, auto, 2)
#
# Cases: the shipped quickstart (6 s simulated, one automatic checkpoint at 10 s) and the settled
# paper mesh drum (cases/bench/xu2010-mesh-20rpm-settled.toml, 1,340 beads on the mesh shell and
# caps) run for 0.6 s simulated (about a minute: a checkpoint every 10 s).
set -euo pipefail
bin=$(realpath "$1"); rounds=${2:-3}; when=${3:-auto}; threads=${4:-2}
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sed -e "s|\"\.\./\.\./|\"$PWD/|g" -e "s|\"\.\./|\"$PWD/cases/|g" -e "s|^duration = .*|duration = 0.6|" \
  cases/bench/xu2010-mesh-20rpm-settled.toml > "$tmp/mesh-drum.toml"
grep -q '^duration = 0.6$' "$tmp/mesh-drum.toml"
cp cases/quickstart.toml "$tmp/quickstart.toml"
log=$tmp/log
for r in $(seq 1 "$rounds"); do
  if [ $((r % 2)) -eq 1 ]; then order=(0 "$when"); else order=("$when" 0); fi
  for c in quickstart mesh-drum; do
    for every in "${order[@]}"; do
      tag=$([ "$every" = 0 ] && echo off || echo on)
      rm -rf "$tmp/out"
      start=$(date +%s.%N)
      "$bin" run "$tmp/$c.toml" --out "$tmp/out" --threads "$threads" --checkpoint-every "$every" \
        2> "$tmp/err"
      end=$(date +%s.%N)
      said=$(grep -o '[0-9]* checkpoints\? in [0-9.]* s ([0-9.]*% of the run)' "$tmp/err" || echo "no checkpoints")
      echo "$r $c $tag $(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.3f", b - a }') s; $said" | tee -a "$log"
    done
  done
done
python3 - "$log" <<'PY'
import statistics, sys
runs = {}
for line in open(sys.argv[1]):
    f = line.split()
    runs.setdefault((f[1], int(f[0])), {})[f[2]] = float(f[3])
for case in sorted({c for c, _ in runs}):
    ratios = [v["on"] / v["off"] for (c, _), v in sorted(runs.items()) if c == case and len(v) == 2]
    print(f"{case}: median on/off {statistics.median(ratios):.4f} over {len(ratios)} rounds "
          f"({min(ratios):.4f}-{max(ratios):.4f})")
PY
