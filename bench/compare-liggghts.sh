#!/usr/bin/env bash
# Speed comparison of tumble and LIGGGHTS on the validation drum benchmark: 1200 glass beads in
# the xu2010 drum at 20 RPM, 20,000 steps of 1e-6 s from a settled bed, as a mesh drum
# (cases/bench/xu2010-mesh-20rpm-settled.toml, bench/liggghts/drum-mesh.in) and as an analytic
# drum (cases/bench/xu2010-20rpm-settled.toml, bench/liggghts/drum-analytic.in).
#
#   bench/compare-liggghts.sh [options] [TUMBLE [REPS]]
#
#   TUMBLE  the tumble binary (default target/release/tumble; this script builds nothing)
#   REPS    repetitions of every run (default 3)
#
# Options:
#   --steps N        steps per run for both codes (default 20000, the benchmark's; a smaller N
#                    is for trying the script out, not for quoting)
#   --vv             also time tumble on bench/liggghts/tumble/*-vv.toml, the same cases with
#                    integrator = "velocity_verlet" (LIGGGHTS' fix nve/sphere is velocity
#                    Verlet), against the same LIGGGHTS runs
#   --surface-caps   in the analytic LIGGGHTS case, give the end caps a rotating surface
#                    velocity instead of turning their meshes (drum-analytic.in surfcaps = 1)
#   --ranks BIN      also time tumble split across 2 MPI ranks of one thread each:
#                    `mpirun -np 2 BIN check-ranks CASE --steps N` with BIN the MPI build
#                    (target/mpi/release/tumble, docs/parallel.md); its rate is P*N over the
#                    slower rank's loop seconds
#   --work DIR       folder for the converted inputs, logs and results
#                    (default bench/liggghts/work)
#   -h, --help       this text
#
# Environment: LIGGGHTS (default liggghts), MPIRUN (default mpirun), MPIRUN_FLAGS (extra mpirun
# flags; --allow-run-as-root is added for Open MPI when running as root).
#
# Each repetition runs, per case, LIGGGHTS on 1 rank and on 2 ranks (mpirun -np 2) and tumble
# with --threads 1 and --threads 2, the two codes alternating (the order is swapped every other
# repetition). LIGGGHTS' rate is P*M/X from its "Loop time of X on N procs for M steps with P
# atoms"; tumble's is the p-steps/s column of `tumble bench`. The summary gives, per case and
# rank/thread count, the median particle-steps/s of each code and the median over repetitions
# of the ratio tumble/LIGGGHTS (each repetition's tumble run over the same repetition's
# LIGGGHTS run). Every measurement is also written to WORK/results.tsv.
set -euo pipefail

usage() { sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; }
die() { echo "compare-liggghts: $*" >&2; exit 1; }

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
caller="$(pwd)"
# A path given on the command line is relative to where the script was called from; the
# defaults are relative to the repository root, where everything runs.
from_caller() { if [[ "$1" = /* ]]; then printf '%s' "$1"; else printf '%s/%s' "$caller" "$1"; fi; }

steps=20000
vv=0
surfcaps=0
ranks_bin=""
work="bench/liggghts/work"
positional=()
while [[ $# -gt 0 ]]; do
    case "$1" in
        --steps) [[ $# -ge 2 ]] || die "--steps needs a value"; steps="$2"; shift 2 ;;
        --steps=*) steps="${1#*=}"; shift ;;
        --vv) vv=1; shift ;;
        --surface-caps) surfcaps=1; shift ;;
        --ranks) [[ $# -ge 2 ]] || die "--ranks needs the MPI build's binary"; ranks_bin="$(from_caller "$2")"; shift 2 ;;
        --work) [[ $# -ge 2 ]] || die "--work needs a value"; work="$(from_caller "$2")"; shift 2 ;;
        --work=*) work="$(from_caller "${1#*=}")"; shift ;;
        -h|--help) usage; exit 0 ;;
        --) shift; positional+=("$@"); break ;;
        -*) die "unknown option $1 (see --help)" ;;
        *) positional+=("$1"); shift ;;
    esac
done
[[ ${#positional[@]} -le 2 ]] || die "too many arguments (see --help)"
if [[ ${#positional[@]} -ge 1 ]]; then tumble="$(from_caller "${positional[0]}")"; else tumble="target/release/tumble"; fi
reps="${positional[1]:-3}"
cd "$root"

[[ "$reps" =~ ^[1-9][0-9]*$ ]] || die "REPS must be a positive integer, got '$reps'"
[[ "$steps" =~ ^[1-9][0-9]*$ ]] || die "--steps must be a positive integer, got '$steps'"

# --- tools ----------------------------------------------------------------------------------
liggghts="${LIGGGHTS:-liggghts}"
mpirun="${MPIRUN:-mpirun}"
command -v python3 >/dev/null 2>&1 || die "python3 not found (needed to convert the inputs)"
command -v "$liggghts" >/dev/null 2>&1 ||
    die "LIGGGHTS not found: '$liggghts' is not on PATH (install LIGGGHTS 3.8, e.g. the Debian/Ubuntu package 'liggghts', or set LIGGGHTS=/path/to/liggghts)"
command -v "$mpirun" >/dev/null 2>&1 ||
    die "mpirun not found: '$mpirun' is not on PATH (install an MPI, e.g. openmpi-bin, or set MPIRUN=/path/to/mpirun)"
[[ -e "$tumble" ]] || die "tumble binary '$tumble' not found (build it with 'cargo build --release' or pass its path)"
[[ -x "$tumble" && ! -d "$tumble" ]] || die "tumble binary '$tumble' is not an executable file"
[[ -z "$ranks_bin" || -x "$ranks_bin" ]] || die "--ranks: '$ranks_bin' is not an executable (build it: cargo build --release -p tumble-cli --features mpi --target-dir target/mpi)"

read -r -a mpi_flags <<< "${MPIRUN_FLAGS:-}"
if "$mpirun" --version 2>&1 | grep -qi "open mpi\|open-mpi\|openrte"; then
    if [[ $(id -u) -eq 0 ]]; then mpi_flags+=(--allow-run-as-root); fi
    cores=$(nproc 2>/dev/null || echo 1)
    if [[ $cores -lt 2 ]]; then mpi_flags+=(--oversubscribe); fi
fi

# --- inputs ---------------------------------------------------------------------------------
mkdir -p "$work"
for wall in shell back front; do
    python3 bench/liggghts/stl2ascii.py "geometry/xu2010-drum-$wall.stl" "$work/xu2010-drum-$wall.stl" 2>/dev/null
done
python3 bench/liggghts/csv2data.py cases/states/xu2010-mesh-settled.csv "$work/xu2010-mesh-settled.data" 2>/dev/null
python3 bench/liggghts/csv2data.py cases/states/xu2010-settled.csv "$work/xu2010-settled.data" 2>/dev/null

# case name | LIGGGHTS input | data file | extra -var | tumble case file(s), space separated
cases=(mesh analytic)
declare -A lig_in=([mesh]=bench/liggghts/drum-mesh.in [analytic]=bench/liggghts/drum-analytic.in)
declare -A lig_data=([mesh]="$work/xu2010-mesh-settled.data" [analytic]="$work/xu2010-settled.data")
declare -A lig_extra=([mesh]="" [analytic]="-var surfcaps $surfcaps")
declare -A tum_case=([mesh]=cases/bench/xu2010-mesh-20rpm-settled.toml [analytic]=cases/bench/xu2010-20rpm-settled.toml)
declare -A tum_vv=([mesh]=bench/liggghts/tumble/xu2010-mesh-20rpm-settled-vv.toml [analytic]=bench/liggghts/tumble/xu2010-20rpm-settled-vv.toml)
for c in "${cases[@]}"; do
    for f in "${lig_in[$c]}" "${tum_case[$c]}"; do [[ -f "$f" ]] || die "missing $f"; done
    if [[ $vv -eq 1 ]]; then [[ -f "${tum_vv[$c]}" ]] || die "missing ${tum_vv[$c]}"; fi
done

results="$work/results.tsv"
printf 'rep\tcase\tcode\tn\tparticles\tsteps\tseconds\tparticle_steps_per_s\n' > "$results"

# --- runners --------------------------------------------------------------------------------
# run_liggghts CASE NP REP: appends one row to results.tsv
run_liggghts() {
    local c="$1" np="$2" rep="$3"
    local tag="$c-np$np-rep$rep"
    local log="$work/log.$tag" screen="$work/screen.$tag"
    local -a cmd=("$liggghts" -in "${lig_in[$c]}" -log "$log"
        -var datafile "${lig_data[$c]}" -var meshdir "$work" -var steps "$steps" -var diag 0)
    # shellcheck disable=SC2206
    local -a extra=(${lig_extra[$c]})
    cmd+=("${extra[@]}")
    if [[ $np -gt 1 ]]; then cmd=("$mpirun" "${mpi_flags[@]}" -np "$np" "${cmd[@]}"); fi
    # Not -screen none: LIGGGHTS 3.8 crashes in fix mesh/surface without a screen.
    if ! OMP_NUM_THREADS=1 "${cmd[@]}" > "$screen" 2>&1; then
        echo "compare-liggghts: LIGGGHTS failed: ${cmd[*]}" >&2
        tail -n 20 "$screen" >&2
        exit 1
    fi
    local line
    line=$(grep -a "^Loop time of" "$log" | tail -n 1) ||
        die "no 'Loop time of' line in $log (screen output: $screen)"
    # Loop time of X on N procs for M steps with P atoms
    python3 - "$line" "$np" "$rep" "$c" >> "$results" <<'EOF'
import re, sys
line, np_, rep, case = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
m = re.match(r"Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms", line)
if not m:
    sys.exit(f"compare-liggghts: cannot parse {line!r}")
x, n, steps, atoms = float(m[1]), int(m[2]), int(m[3]), int(m[4])
if n != np_:
    sys.exit(f"compare-liggghts: LIGGGHTS ran on {n} procs, expected {np_}")
print(f"{rep}\t{case}\tliggghts\t{n}\t{atoms}\t{steps}\t{x}\t{atoms * steps / x}")
EOF
    tail -n 1 "$results" | awk -F'\t' '{printf "  %-11s LIGGGHTS %d rank(s): %.4e p-steps/s (%s s)\n", $2, $4, $8, $7}'
}

# run_tumble CASE LABEL TOML THREADS REP: appends one row to results.tsv
run_tumble() {
    local c="$1" label="$2" toml="$3" threads="$4" rep="$5"
    local out="$work/tumble.$label-t$threads-rep$rep"
    if ! "$tumble" bench "$toml" --threads "$threads" --steps "$steps" > "$out.out" 2> "$out.err"; then
        echo "compare-liggghts: tumble failed: $tumble bench $toml --threads $threads --steps $steps" >&2
        tail -n 20 "$out.err" >&2
        exit 1
    fi
    python3 - "$out.out" "$toml" "$threads" "$rep" "$label" >> "$results" <<'EOF'
import sys
path, toml, threads, rep, label = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4], sys.argv[5]
lines = open(path).read().splitlines()
head = next((l.split() for l in lines if l.split()[:1] == ["case"]), None)
if head is None or "p-steps/s" not in head:
    sys.exit(f"compare-liggghts: no 'p-steps/s' column in the tumble bench output {path}")
col = {name: k for k, name in enumerate(head)}
for l in lines:
    w = l.split()
    if len(w) == len(head) and w[0] == toml and int(w[col["threads"]]) == threads:
        p, s, rate = int(w[col["particles"]]), int(w[col["steps"]]), float(w[col["p-steps/s"]])
        print(f"{rep}\t{label}\ttumble\t{threads}\t{p}\t{s}\t{p * s / rate}\t{rate}")
        break
else:
    sys.exit(f"compare-liggghts: no row for {toml} with {threads} thread(s) in {path}")
EOF
    tail -n 1 "$results" | awk -F'\t' '{printf "  %-11s tumble   %d thread(s): %.4e p-steps/s\n", $2, $4, $8}'
}

# run_tumble_ranks CASE TOML REP: appends one row to results.tsv
run_tumble_ranks() {
    local c="$1" toml="$2" rep="$3"
    local out="$work/tumble.$c-np2-rep$rep"
    if ! "$mpirun" "${mpi_flags[@]}" -np 2 "$ranks_bin" check-ranks "$toml" --steps "$steps" --out "$out.csv" > "$out.out" 2> "$out.err"; then
        echo "compare-liggghts: tumble on 2 ranks failed: $ranks_bin check-ranks $toml --steps $steps" >&2
        tail -n 20 "$out.err" >&2
        exit 1
    fi
    python3 - "$out.err" "$rep" "$c" "$steps" >> "$results" <<'EOF'
import re, sys
path, rep, case, steps = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
text = open(path).read()
ranks = re.findall(r"(\d+): (\d+) owned, .*? (\d+) steps in (\S+) s", text)
if len(ranks) != 2:
    sys.exit(f"compare-liggghts: expected 2 ranks' lines in {path}")
particles = sum(int(r[1]) for r in ranks)
seconds = max(float(r[3]) for r in ranks)
print(f"{rep}\t{case}\ttumble-ranks\t2\t{particles}\t{steps}\t{seconds}\t{particles * steps / seconds}")
EOF
    tail -n 1 "$results" | awk -F'\t' '{printf "  %-11s tumble   2 rank(s): %.4e p-steps/s\n", $2, $8}'
}

run_all_liggghts() { local c="$1" rep="$2"; run_liggghts "$c" 1 "$rep"; run_liggghts "$c" 2 "$rep"; }
run_all_tumble() {
    local c="$1" rep="$2" t
    for t in 1 2; do
        run_tumble "$c" "$c" "${tum_case[$c]}" "$t" "$rep"
        if [[ $vv -eq 1 ]]; then run_tumble "$c" "$c-vv" "${tum_vv[$c]}" "$t" "$rep"; fi
    done
    if [[ -n "$ranks_bin" ]]; then run_tumble_ranks "$c" "${tum_case[$c]}" "$rep"; fi
}

echo "tumble:   $tumble"
echo "LIGGGHTS: $(command -v "$liggghts"), mpirun: $(command -v "$mpirun") ${mpi_flags[*]}"
echo "steps:    $steps per run, $reps repetition(s); inputs and logs in $work"
load=$(cut -d' ' -f1 /proc/loadavg 2>/dev/null || echo "?")
echo "load average before the runs: $load on $(nproc 2>/dev/null || echo '?') cores (other work on the machine distorts the 2-rank/2-thread figures)"

for ((rep = 1; rep <= reps; rep++)); do
    echo "repetition $rep/$reps"
    for c in "${cases[@]}"; do
        if (( rep % 2 == 1 )); then
            run_all_liggghts "$c" "$rep"; run_all_tumble "$c" "$rep"
        else
            run_all_tumble "$c" "$rep"; run_all_liggghts "$c" "$rep"
        fi
    done
done

# --- summary --------------------------------------------------------------------------------
echo
python3 - "$results" "$vv" <<'EOF'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1]), delimiter="\t"))
vv = sys.argv[2] == "1"
rate = {}
for r in rows:
    rate[(r["rep"], r["case"], r["code"], int(r["n"]))] = float(r["particle_steps_per_s"])
reps = sorted({r["rep"] for r in rows}, key=int)
labels = [("mesh", "mesh", "mesh drum"), ("analytic", "analytic", "analytic drum")]
if vv:
    labels = [("mesh", "mesh", "mesh drum"), ("mesh", "mesh-vv", "mesh drum, tumble velocity_verlet"),
              ("analytic", "analytic", "analytic drum"), ("analytic", "analytic-vv", "analytic drum, tumble velocity_verlet")]
print(f"particle-steps/s, median of {len(reps)} repetition(s); ratio = median of tumble/LIGGGHTS per repetition")
print(f"{'case':<38} {'ranks|threads':>13} {'LIGGGHTS':>12} {'tumble':>12} {'tumble/LIGGGHTS':>16}")
for lcase, tcase, name in labels:
    for n in (1, 2):
        lig = [rate[(k, lcase, "liggghts", n)] for k in reps if (k, lcase, "liggghts", n) in rate]
        tum = [rate[(k, tcase, "tumble", n)] for k in reps if (k, tcase, "tumble", n) in rate]
        ratios = [rate[(k, tcase, "tumble", n)] / rate[(k, lcase, "liggghts", n)] for k in reps
                  if (k, tcase, "tumble", n) in rate and (k, lcase, "liggghts", n) in rate]
        if not (lig and tum and ratios):
            continue
        print(f"{name:<38} {n:>13} {statistics.median(lig):>12.4e} {statistics.median(tum):>12.4e} "
              f"{statistics.median(ratios):>16.3f}")
    # tumble split across 2 ranks (--ranks), against LIGGGHTS on 2 ranks
    key = lambda k, code, n: (k, lcase if code == "liggghts" else tcase, code, n)
    ranks = [(rate[key(k, "tumble-ranks", 2)], rate[key(k, "liggghts", 2)]) for k in reps
             if key(k, "tumble-ranks", 2) in rate and key(k, "liggghts", 2) in rate]
    if ranks:
        print(f"{name + ', tumble on 2 ranks':<38} {2:>13} {statistics.median(l for _, l in ranks):>12.4e} "
              f"{statistics.median(t for t, _ in ranks):>12.4e} {statistics.median(t / l for t, l in ranks):>16.3f}")
EOF
echo
echo "all runs: $results"
