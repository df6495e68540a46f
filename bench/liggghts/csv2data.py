#!/usr/bin/env python3
"""Convert a tumble particle state (CSV) into a LIGGGHTS data file for `read_data`.

The CSV is what tumble writes for a state (cases/states/*.csv), with the header

    id,tag,radius,x,y,z,vx,vy,vz,wx,wy,wz

(SI units: m, m/s, rad/s). The data file is for `atom_style granular` (the same columns as
`atom_style sphere`):

    Atoms:       atom-ID atom-type diameter density x y z
    Velocities:  atom-ID vx vy vz wx wy wz

LIGGGHTS atom IDs must be positive, so atom-ID = tumble id + 1 (the CSV ids must be distinct
integers >= 0; the rows are written in id order). Every bead gets the same atom type (default 1)
and density (default 2456 kg/m^3, the glass of the xu2010 cases: the CSV does not store the
material). `tag` has no LIGGGHTS counterpart and is dropped.

The data file declares `--atom-types` types (default 2: type 1 the beads, type 2 the walls,
which have no atoms but need a type for their material properties) and the box given by
`--box` (default: the `domain` of cases/bench/xu2010-mesh-20rpm-settled.toml). Every bead must
lie inside the box.

Python 3 standard library only.

    python3 bench/liggghts/csv2data.py cases/states/xu2010-mesh-settled.csv out.data
"""

import argparse
import csv
import math
import sys

HEADER = ["id", "tag", "radius", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz"]
DEFAULT_BOX = [-0.15, 0.15, -0.15, 0.15, -0.05, 0.05]


def fmt(v):
    """Shortest text that reads back as the same double."""
    return repr(float(v))


def read_state(path):
    with open(path, newline="") as f:
        reader = csv.reader(f)
        try:
            header = [h.strip() for h in next(reader)]
        except StopIteration:
            raise SystemExit(f"{path}: empty file")
        if header != HEADER:
            raise SystemExit(f"{path}: header is {','.join(header)!r}, expected {','.join(HEADER)!r}")
        rows = []
        for lineno, row in enumerate(reader, start=2):
            if not row or all(not c.strip() for c in row):
                continue
            if len(row) != len(HEADER):
                raise SystemExit(f"{path}:{lineno}: {len(row)} fields, expected {len(HEADER)}")
            try:
                pid = int(row[0])
                values = [float(c) for c in row[2:]]
            except ValueError as e:
                raise SystemExit(f"{path}:{lineno}: {e}")
            if pid < 0:
                raise SystemExit(f"{path}:{lineno}: negative id {pid}")
            if not all(math.isfinite(v) for v in values):
                raise SystemExit(f"{path}:{lineno}: non-finite value")
            if values[0] <= 0.0:
                raise SystemExit(f"{path}:{lineno}: radius {values[0]} must be > 0")
            rows.append((pid, values))
    if not rows:
        raise SystemExit(f"{path}: no particles")
    rows.sort(key=lambda r: r[0])
    for a, b in zip(rows, rows[1:]):
        if a[0] == b[0]:
            raise SystemExit(f"{path}: id {a[0]} appears twice")
    return rows


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("csv", help="tumble state CSV (id,tag,radius,x,y,z,vx,vy,vz,wx,wy,wz)")
    p.add_argument("data", help="LIGGGHTS data file to write ('-' for stdout)")
    p.add_argument("--density", type=float, default=2456.0, help="bead density in kg/m^3 (default 2456)")
    p.add_argument("--type", type=int, default=1, help="atom type of the beads (default 1)")
    p.add_argument("--atom-types", type=int, default=2, help="atom types declared (default 2: beads and walls)")
    p.add_argument("--box", type=float, nargs=6, default=DEFAULT_BOX,
                   metavar=("XLO", "XHI", "YLO", "YHI", "ZLO", "ZHI"),
                   help="simulation box in m (default: -0.15 0.15 -0.15 0.15 -0.05 0.05)")
    args = p.parse_args(argv)

    if not (1 <= args.type <= args.atom_types):
        p.error(f"--type {args.type} is not within 1..{args.atom_types}")
    if not (args.density > 0.0):
        p.error("--density must be > 0")
    box = args.box
    for lo, hi, axis in ((box[0], box[1], "x"), (box[2], box[3], "y"), (box[4], box[5], "z")):
        if not lo < hi:
            p.error(f"--box: {axis}lo {lo} must be below {axis}hi {hi}")

    rows = read_state(args.csv)
    for pid, v in rows:
        r, x, y, z = v[0], v[1], v[2], v[3]
        if not (box[0] <= x <= box[1] and box[2] <= y <= box[3] and box[4] <= z <= box[5]):
            raise SystemExit(f"{args.csv}: particle {pid} at ({x}, {y}, {z}) is outside the box {box}")

    out = []
    out.append(f"LIGGGHTS data file from {args.csv} (tumble state; atom-ID = id + 1)")
    out.append("")
    out.append(f"{len(rows)} atoms")
    out.append(f"{args.atom_types} atom types")
    out.append("")
    out.append(f"{fmt(box[0])} {fmt(box[1])} xlo xhi")
    out.append(f"{fmt(box[2])} {fmt(box[3])} ylo yhi")
    out.append(f"{fmt(box[4])} {fmt(box[5])} zlo zhi")
    out.append("")
    out.append("Atoms")
    out.append("")
    for pid, v in rows:
        r, x, y, z = v[0], v[1], v[2], v[3]
        out.append(f"{pid + 1} {args.type} {fmt(2.0 * r)} {fmt(args.density)} {fmt(x)} {fmt(y)} {fmt(z)}")
    out.append("")
    out.append("Velocities")
    out.append("")
    for pid, v in rows:
        out.append(f"{pid + 1} " + " ".join(fmt(c) for c in v[4:10]))
    text = "\n".join(out) + "\n"

    if args.data == "-":
        sys.stdout.write(text)
    else:
        with open(args.data, "w") as f:
            f.write(text)
        print(f"{args.data}: {len(rows)} atoms from {args.csv}", file=sys.stderr)


if __name__ == "__main__":
    main()
