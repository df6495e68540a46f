#!/usr/bin/env bash
# Repeated, alternated timing of issue 5's scaling and thread targets, with medians over rounds.
#
#   bench/scaling-rounds.sh [options] [TUMBLE... [ROUNDS]]
#
#   TUMBLE  tumble binaries (default target/release/tumble; this script builds nothing). With
#           two or more, each round times each binary in turn, so that builds are compared in
#           the same minutes of the machine
#   ROUNDS  rounds (default 5; the last argument, when it is a number)
#
# Options:
#   --sizes LIST   scaling drums, comma-separated multiples of 10000 (default
#                  10000,20000,100000,1000000; 10^6 takes about 2.5 minutes a round)
#   --no-drums     leave out the two 1200-bead validation drums (cases/bench/*settled.toml)
#   --out FILE     where every measurement goes, one per line (default
#                  target/scaling-rounds.tsv)
#   -h, --help     this text
#
# A round times, for each binary, each size (and the 1200-bead drums, 20,000 steps) at 1 and 2
# threads with `tumble bench`, the 10^6 drum in its own process. Every other round reverses the
# order of the binaries, of the sizes and of the thread counts, so that neither end of a round
# always falls in the same part of a slow spell of the machine. Per round and binary it derives
#   - the 2-thread parallel efficiency of each size, t1 / (2 t2), from the two runs of that size
#     taken one after the other;
#   - the linear cost: the largest over the smallest ns per particle-step across the scaling
#     sizes, at 1 and at 2 threads;
#   - for the 1200-bead drums, the 2-thread speed-up t1 / t2 (the target: not below 1);
# and prints each round's values with their medians and ranges over the rounds; with two or
# more binaries also the median over rounds of each one's ns per particle-step over the
# first's. On a shared machine single runs vary by tens of per cent within minutes: quote
# medians over rounds.
set -euo pipefail

usage() { sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; }
die() { echo "scaling-rounds: $*" >&2; exit 1; }

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
caller="$(pwd)"
from_caller() { if [[ "$1" = /* ]]; then printf '%s' "$1"; else printf '%s/%s' "$caller" "$1"; fi; }

sizes="10000,20000,100000,1000000"
drums=1
out="target/scaling-rounds.tsv"
positional=()
while [[ $# -gt 0 ]]; do
    case "$1" in
        --sizes) [[ $# -ge 2 ]] || die "--sizes needs a value"; sizes="$2"; shift 2 ;;
        --sizes=*) sizes="${1#*=}"; shift ;;
        --no-drums) drums=0; shift ;;
        --out) [[ $# -ge 2 ]] || die "--out needs a value"; out="$(from_caller "$2")"; shift 2 ;;
        --out=*) out="$(from_caller "${1#*=}")"; shift ;;
        -h|--help) usage; exit 0 ;;
        -*) die "unknown option $1 (see --help)" ;;
        *) positional+=("$1"); shift ;;
    esac
done
rounds=5
if [[ ${#positional[@]} -ge 1 && "${positional[-1]}" =~ ^[0-9]+$ ]]; then
    rounds="${positional[-1]}"
    unset 'positional[-1]'
fi
binaries=()
for b in "${positional[@]}"; do binaries+=("$(from_caller "$b")"); done
[[ ${#binaries[@]} -ge 1 ]] || binaries=("target/release/tumble")
cd "$root"

[[ "$rounds" =~ ^[1-9][0-9]*$ ]] || die "ROUNDS must be a positive integer, got '$rounds'"
[[ "$sizes" =~ ^[1-9][0-9]*(,[1-9][0-9]*)*$ ]] || die "--sizes must be a comma-separated list of particle counts, got '$sizes'"
for b in "${binaries[@]}"; do
    [[ -x "$b" ]] || die "tumble binary '$b' not found (build it with 'cargo build --release' or pass its path)"
done
command -v python3 >/dev/null 2>&1 || die "python3 not found (needed for the medians)"
mkdir -p "$(dirname "$out")"

IFS=',' read -r -a size_list <<<"$sizes"
small=()
large=()
for n in "${size_list[@]}"; do
    if [[ "$n" -ge 1000000 ]]; then large+=("$n"); else small+=("$n"); fi
done

# `tumble bench` prints its table on stdout; from the end of each row: ns/p-s is the 8th field,
# threads the 12th. The case name (one or more words) comes first.
bench() { # label threads args...
    local label="$1" threads="$2"
    shift 2
    "$tumble" bench "$@" --threads "$threads" 2>/dev/null |
        awk -v label="$label" -v round="$round" -v build="$build" 'NR > 1 && NF >= 12 {
            name = $1; for (i = 2; i <= NF - 12; i++) name = name " " $i
            if (label == "scaling") { name = $(NF - 13) }
            print round "\t" build "\t" label "\t" name "\t" $(NF - 11) "\t" $(NF - 7)
        }' >>"$out" || die "'$tumble bench $* --threads $threads' failed"
}

# Reverses the words it is given.
reverse() { local k; for ((k = $#; k >= 1; k--)); do printf '%s ' "${!k}"; done; }

one_round() {
    local order="1,2" parts=()
    ((round % 2)) || order="2,1"
    ((${#small[@]} == 0)) || parts+=("small")
    ((${#large[@]} == 0)) || parts+=("large")
    ((drums == 0)) || parts+=("drums")
    ((round % 2)) || read -r -a parts <<<"$(reverse "${parts[@]}")"
    for part in "${parts[@]}"; do
        case "$part" in
            small) bench scaling "$order" --scaling "$(IFS=','; echo "${small[*]}")" ;;
            large) for n in "${large[@]}"; do bench scaling "$order" --scaling "$n"; done ;;
            drums) bench drum "$order" cases/bench/xu2010-20rpm-settled.toml cases/bench/xu2010-mesh-20rpm-settled.toml ;;
        esac
    done
}

printf 'round\tbuild\tkind\tcase\tthreads\tns_per_particle_step\n' >"$out"
for round in $(seq "$rounds"); do
    builds=("${!binaries[@]}")
    ((round % 2)) || read -r -a builds <<<"$(reverse "${builds[@]}")"
    for build in "${builds[@]}"; do
        tumble="${binaries[build]}"
        one_round
    done
    echo "round $round of $rounds done" >&2
done

python3 - "$out" "${binaries[@]}" <<'EOF'
import csv, statistics, sys

rows = list(csv.DictReader(open(sys.argv[1]), delimiter="\t"))
binaries = sys.argv[2:]
ns = {}
for r in rows:
    key = (int(r["round"]), int(r["build"]), r["kind"], r["case"], int(r["threads"]))
    ns[key] = float(r["ns_per_particle_step"])
rounds = sorted({k[0] for k in ns})
sizes = sorted({int(k[3]) for k in ns if k[2] == "scaling"})
drums = sorted({k[3] for k in ns if k[2] == "drum"})
cases = [("scaling", str(n)) for n in sizes] + [("drum", d) for d in drums]


def summary(values):
    return (f"median {statistics.median(values):.3f} "
            f"(range {min(values):.3f}-{max(values):.3f}, {len(values)} rounds)")


def name(kind, case):
    return f"{case} beads" if kind == "scaling" else case.split("/")[-1]


for b, binary in enumerate(binaries):
    print(f"== {binary}")
    print("ns per particle-step, per round (1 thread / 2 threads):")
    for r in rounds:
        cells = [f"{name(k, c)}: {ns[(r, b, k, c, 1)]:.1f} / {ns[(r, b, k, c, 2)]:.1f}"
                 for k, c in cases]
        print(f"  round {r}: " + "; ".join(cells))
    for n in sizes:
        eff = [ns[(r, b, "scaling", str(n), 1)] / (2 * ns[(r, b, "scaling", str(n), 2)])
               for r in rounds]
        print(f"2-thread efficiency, {n} beads: {summary(eff)}")
    if len(sizes) > 1:
        for t in (1, 2):
            per = [[ns[(r, b, "scaling", str(n), t)] for n in sizes] for r in rounds]
            print(f"linear cost {sizes[0]}-{sizes[-1]} beads, {t} thread(s), "
                  f"largest / smallest: {summary([max(p) / min(p) for p in per])}")
    for d in drums:
        up = [ns[(r, b, "drum", d, 1)] / ns[(r, b, "drum", d, 2)] for r in rounds]
        print(f"2-thread speed-up, {name('drum', d)}: {summary(up)}")
    print()
for b, binary in enumerate(binaries[1:], start=1):
    print(f"== {binary} over {binaries[0]}, ns per particle-step")
    for k, c in cases:
        for t in (1, 2):
            ratio = [ns[(r, b, k, c, t)] / ns[(r, 0, k, c, t)] for r in rounds]
            print(f"{name(k, c)}, {t} thread(s): {summary(ratio)}")
    print()
EOF
