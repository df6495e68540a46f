#!/usr/bin/env bash
# Instructions per particle-step of tumble binaries on the benchmark cases, counted by
# valgrind's callgrind (deterministic: unlike wall-clock time on a shared machine, the count
# does not vary from run to run). The count of a run of 2*S steps minus that of S steps is the
# cost of S steps alone, without the set-up.
#
#   bench/instructions.sh [STEPS] BINARY...      (default STEPS = 2000)
#
# Prints, per binary and case, the instructions per particle-step. Instructions are a proxy
# for time that ignores memory stalls: quote them beside alternated timings, not instead.
set -euo pipefail
cd "$(dirname "$0")/.."
steps=2000
if [[ "${1:-}" =~ ^[0-9]+$ ]]; then steps=$1; shift; fi
cases=(${CASES:-cases/bench/xu2010-20rpm-settled.toml cases/bench/xu2010-mesh-20rpm-settled.toml})
# Prints "instructions particles" of one run.
count() { # binary case steps
  valgrind --tool=callgrind --callgrind-out-file=/dev/null "$1" bench --threads 1 --steps "$3" "$2" 2>&1 |
    awk '/Collected :/ { n = $NF } /settled/ { p = $3 } END { print n, p }'
}
printf "%-40s %-45s %s\n" binary case "instructions/particle-step"
for b in "$@"; do
  for c in "${cases[@]}"; do
    read -r one particles < <(count "$b" "$c" "$steps")
    read -r two _ < <(count "$b" "$c" $((2 * steps)))
    awk -v a="$one" -v b="$two" -v s="$steps" -v p="$particles" -v bin="$b" -v c="$c" \
      'BEGIN { printf "%-40s %-45s %.1f\n", bin, c, (b - a) / (s * p) }'
  done
done
