#!/usr/bin/env bash
# 2 MPI ranks against 2 threads against 1 thread on the 10^5-bead lifter drum of
# `tumble bench --scaling` (issue 26, docs/performance.md, "Runs across ranks"), alternated.
#
#   bench/ranks-scaling.sh [REPS [BEADS [STEPS]]]     (defaults 3, 100000, 500)
#
# Needs target/release/tumble (cargo build --release), target/mpi/release/tumble (the MPI
# build, docs/parallel.md), mpirun, and the scaling drum's slice, prepared once by
# `target/release/tumble bench --scaling 10000` in target/tumble-bench. Each repetition runs,
# in an order that alternates:
# - `tumble bench --scaling BEADS --threads 1,2` (the undivided run as users run it: 10
#   untimed steps, then 500 timed);
# - `mpirun -np 2 tumble check-ranks --scaling BEADS --steps STEPS` (each rank one thread;
#   its loop time is the slower rank's, its exchange time and bytes are per rank);
# - with WITH_LIGGGHTS=1, LIGGGHTS 3.8 on 1 and 2 ranks on the same drum
#   (bench/liggghts/drum-scaling.in, inputs from bench/liggghts/scaling-drum.py), STEPS steps;
# and prints particle-steps per second of each. The last lines give the medians and the
# medians over repetitions of the ratios.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
reps=${1:-3}
beads=${2:-100000}
steps=${3:-500}
mpirun=(mpirun --oversubscribe)
[[ $(id -u) -ne 0 ]] || mpirun+=(--allow-run-as-root)
work=$(mktemp -d)
results="$work/results.tsv"
: > "$results"
bench() {
    target/release/tumble bench --scaling "$beads" --threads 1,2 > "$work/bench.out" 2> /dev/null
    awk -v rep="$1" '/^case/ { table = 1; next } table && $1 == "lifter" { printf "%s\tthreads-%s\t%s\n", rep, $5, $8 }' "$work/bench.out" >> "$results"
}
ranks() {
    "${mpirun[@]}" -np 2 target/mpi/release/tumble check-ranks --scaling "$beads" --steps "$steps" \
        --out "$work/ranks.csv" 2> "$work/ranks.err" > /dev/null
    python3 - "$work/ranks.err" "$1" "$beads" "$steps" >> "$results" <<'PY'
import re, sys
text, rep, beads, steps = open(sys.argv[1]).read(), sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
lines = re.findall(r"(\d+): (\d+) owned, (\d+) ghosts, .*?\((\d+) bytes per force evaluation\), (\d+) steps in (\S+) s; "
                   r"exchanges: (\S+) s \((\S+) us per step.*?\), (\d+) bytes sent", text)
if len(lines) != 2:
    sys.exit(f"ranks-scaling: expected two ranks' lines in {sys.argv[1]}:\n{text}")
seconds = max(float(l[5]) for l in lines)
print(f"{rep}\tranks-2\t{beads * steps / seconds}")
for l in lines:
    print(f"{rep}\trank-{l[0]}\towned {l[1]} ghosts {l[2]} halo {l[3]} B/evaluation, exchanges {l[7]} us/step, "
          f"{int(l[8]) / steps:.0f} B/step", file=sys.stderr)
PY
}
liggghts() {
    [[ "${WITH_LIGGGHTS:-0}" == 1 ]] || return 0
    local np
    for np in 1 2; do
        # From the scratch folder: LIGGGHTS writes restart_forced_liggghts_*.data where it runs.
        (cd "$work" && OMP_NUM_THREADS=1 "${mpirun[@]}" -np $np liggghts -in "$root/bench/liggghts/drum-scaling.in" \
            $(cat "$work/lig/scaling-$beads.vars") -var steps "$steps" -log "$work/log.lig" > "$work/screen.lig" 2>&1) \
            || { echo "ranks-scaling: LIGGGHTS failed"; tail -5 "$work/screen.lig"; exit 1; }
        awk -v rep="$1" -v np=$np '/^Loop time of/ { printf "%s\tliggghts-%s\t%s\n", rep, np, $12 * $9 / $4 }' "$work/log.lig" >> "$results"
    done
}
if [[ "${WITH_LIGGGHTS:-0}" == 1 ]]; then
    python3 bench/liggghts/scaling-drum.py --beads "$beads" "$work/lig" > /dev/null
fi
for ((rep = 1; rep <= reps; rep++)); do
    if (( rep % 2 == 1 )); then bench "$rep"; ranks "$rep"; liggghts "$rep"; else liggghts "$rep"; ranks "$rep"; bench "$rep"; fi
    grep "^$rep	" "$results" | tr '\t' ' '
done
python3 - "$results" <<'PY'
import statistics, sys
rows = [l.rstrip("\n").split("\t") for l in open(sys.argv[1])]
rate = {(r, k): float(v) for r, k, v in rows}
reps = sorted({r for r, _ in rate}, key=int)
med = lambda k: statistics.median(rate[(r, k)] for r in reps)
ratio = statistics.median(rate[(r, "ranks-2")] / rate[(r, "threads-2")] for r in reps)
speed = statistics.median(rate[(r, "ranks-2")] / rate[(r, "threads-1")] for r in reps)
print(f"medians over {len(reps)} repetitions (particle-steps/s): 1 thread {med('threads-1'):.4g}, "
      f"2 threads {med('threads-2'):.4g}, 2 ranks {med('ranks-2'):.4g}; 2 ranks / 2 threads {ratio:.3f}, "
      f"2 ranks / 1 thread {speed:.3f}")
if all((r, "liggghts-2") in rate for r in reps):
    vs = lambda k, l: statistics.median(rate[(r, k)] / rate[(r, l)] for r in reps)
    print(f"LIGGGHTS: 1 rank {med('liggghts-1'):.4g}, 2 ranks {med('liggghts-2'):.4g}; tumble/LIGGGHTS: "
          f"1 thread / 1 rank {vs('threads-1', 'liggghts-1'):.3f}, 2 threads / 2 ranks "
          f"{vs('threads-2', 'liggghts-2'):.3f}, 2 ranks / 2 ranks {vs('ranks-2', 'liggghts-2'):.3f}")
PY
