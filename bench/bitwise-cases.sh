#!/usr/bin/env bash
# Runs every shipped case (shortened) and a set of model variants of the quickstart with one
# tumble binary and writes the SHA-256 of each run's final.csv and timeseries.csv, so that two
# builds can be compared bit for bit:
#
#   bench/bitwise-cases.sh OLD_TUMBLE work/old > old.sha
#   bench/bitwise-cases.sh NEW_TUMBLE work/new > new.sha
#   diff old.sha new.sha          # no output: identical
#
# Each case is copied next to the original (so that its relative paths still resolve) with a
# shorter [simulation] duration, run on 2 threads, and the copy removed.
set -euo pipefail
tumble=$(realpath "$1")
work=$(realpath -m "$2")
cd "$(dirname "$0")/.."
mkdir -p "$work"

# case  duration (s)
cases=(
  "cases/quickstart.toml 6.0"
  "cases/lifter-drum.toml 0.1"
  "cases/xu2010-settle.toml 0.05"
  "cases/xu2010-mesh-settle.toml 0.05"
  "cases/xu2010-20rpm.toml 0.02"
  "cases/xu2010-80rpm.toml 0.02"
  "cases/xu2010-mesh-20rpm.toml 0.02"
  "cases/bench/xu2010-20rpm-settled.toml 0.02"
  "cases/bench/xu2010-mesh-20rpm-settled.toml 0.02"
  "cases/xu2010-fast/xu2010-fast-20rpm.toml 0.2"
  "cases/xu2010-fast/xu2010-fast-80rpm.toml 0.2"
  "tests/cases/small-drum.toml 0.5"
)

# final.csv without its material column, so that runs from before it was added compare.
particles() {
  if head -1 "$1" | grep -q '^id,tag,material,'; then cut -d, -f3 --complement "$1"; else cat "$1"; fi
}

run_case() { # file duration name [sed-expr]
  local file=$1 duration=$2 name=$3 edit=${4:-}
  local copy
  copy="$(dirname "$file")/.bitwise-$name.toml"
  sed -E "s/^duration *=.*/duration = $duration/" "$file" > "$copy"
  if [ -n "$edit" ]; then sed -i -E "$edit" "$copy"; fi
  rm -rf "$work/$name"
  if "$tumble" run "$copy" --out "$work/$name" --quiet --threads 2 > "$work/$name.log" 2>&1; then
    (cd "$work/$name" && echo "$(particles final.csv | sha256sum | cut -d' ' -f1)  $name/final.csv" \
      && sha256sum timeseries.csv | sed "s|  |  $name/|")
  else
    echo "FAILED  $name (see $work/$name.log)"
  fi
  rm -f "$copy"
}

for entry in "${cases[@]}"; do
  read -r file duration <<< "$entry"
  run_case "$file" "$duration" "$(basename "$file" .toml)"
done

# Model variants of the quickstart (1 s): every normal, tangential and history law, and a
# frictionless scene.
variant() { run_case cases/quickstart.toml 1.0 "qs-$1" "$2"; }
variant lsd 's/^normal = "[a-z]*".*/normal = "lsd"\nnormal_stiffness = 2.0e4/'
variant kkn 's/^normal = "[a-z]*".*/normal = "kkn"/'
variant zzyn 's/^normal = "[a-z]*".*/normal = "zzyn"/'
variant ttin-exact 's/^clip_tensile = true/clip_tensile = true\ndamping = "exact"/'
variant noclip 's/^clip_tensile = true/clip_tensile = false/'
variant ltht 's/^tangential = .*/tangential = "ltht"/'
variant zzyt 's/^tangential = .*/tangential = "zzyt"/; s/^restitution = (.*)/restitution = \1\ntangential_damping = 1.0e3/'
variant lsdt 's/^tangential = .*/tangential = "lsd"\ntangential_stiffness = 1.0e4/'
variant ddt-damped 's/^restitution = (.*)/restitution = \1\ntangential_damping = 0.05/'
variant scalar 's/^history = .*/history = "scalar"/'
variant uncorrected 's/^history = .*/history = "uncorrected"/'
variant nohistory 's/^history = .*/history = "none"/'
variant frictionless 's/^friction = .*/friction = 0.0/'
