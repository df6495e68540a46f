#!/usr/bin/env python3
"""The lifter drum of `tumble bench --scaling N` as LIGGGHTS inputs (issue 26,
docs/performance.md, "Runs across ranks"): the beads as a `read_data` file and the shell and
caps as ASCII STL, turned to where tumble's prepared slice left the drum.

    python3 bench/liggghts/scaling-drum.py [--beads N] [--tumble BIN] [--cache DIR] WORK

Reads the slice that `tumble bench --scaling 10000` prepared (CACHE/scaling-slice-v1-10000.csv
and .angle, default target/tumble-bench) and writes into WORK:
- scaling-N.data: N / 10000 copies of the slice side by side along z, as cli/src/bench.rs
  (ScalingDrum::scene) builds the drum (bench/liggghts/csv2data.py does the format);
- scaling-N-{shell,back,front}.stl: the shell from `tumble mesh drum --split` (8
  rectangular lifters) in rings a quarter of a slice long, turned by the slice's angle about
  z, and the caps as discs of the drum's radius;
- scaling-N.vars: the LIGGGHTS variables of bench/liggghts/drum-scaling.in (-var lines).
The drum's dimensions are computed here as in ScalingDrum::default: beads of radius 2.5 mm, a
drum holding 10,000 of them on an FCC lattice at 30% of its volume, slices half a diameter
long, lifters 4% of the diameter, 70% of the critical speed. Standard library only.
"""
import argparse
import csv
import math
import os
import struct
import subprocess
import sys

p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
p.add_argument("work")
p.add_argument("--beads", type=int, default=100000)
p.add_argument("--tumble", default="target/release/tumble")
p.add_argument("--cache", default="target/tumble-bench")
a = p.parse_args()

SLICE = 10000
R = 0.0025
lattice = 2 * R * math.sqrt(2)
D = (8 * SLICE * lattice ** 3 / 4 / (0.3 * math.pi)) ** (1 / 3)
slice_length = 0.5 * D
lifter = 0.04 * D
omega = 0.7 * math.sqrt(9.81 / (0.5 * D))
if a.beads % SLICE:
    sys.exit(f"scaling-drum: --beads must be a multiple of {SLICE}")
slices = a.beads // SLICE
length = slices * slice_length
os.makedirs(a.work, exist_ok=True)

name = f"{a.cache}/scaling-slice-v1-{SLICE}"
try:
    angle = float(open(name + ".angle").read())
    rows = list(csv.DictReader(open(name + ".csv")))
except OSError as e:
    sys.exit(f"scaling-drum: {e}. Fix: prepare the slice with `tumble bench --scaling 10000`")
if len(rows) != SLICE:
    sys.exit(f"scaling-drum: {name}.csv holds {len(rows)} beads, not {SLICE}")

# The beads: slice k shifted by (k - (slices - 1) / 2) slice lengths, ids in that order.
state = f"{a.work}/scaling-{a.beads}.csv"
with open(state, "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["id", "tag", "radius", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz"])
    for k in range(slices):
        shift = (k - 0.5 * (slices - 1)) * slice_length
        for i, r in enumerate(rows):
            z = float(r["z"]) + shift
            w.writerow([k * SLICE + i, k, r["radius"], r["x"], r["y"], repr(z),
                        r["vx"], r["vy"], r["vz"], r["wx"], r["wy"], r["wz"]])
margin = 0.1 * D
box = [-0.5 * D - margin, 0.5 * D + margin] * 2 + [-0.5 * length - margin, 0.5 * length + margin]
subprocess.run([sys.executable, "bench/liggghts/csv2data.py", state, f"{a.work}/scaling-{a.beads}.data",
                "--density", "2500", "--box", *map(repr, box)], check=True)

# The walls: tumble's generator, turned by the slice's angle, as ASCII STL. The shell is made
# of rings a quarter of a slice long (tumble's own shell has triangles the drum's length,
# which LIGGGHTS refuses as too thin and would bin poorly): 4 N / 10000 copies of one ring.
RINGS = 4 * slices
ring = length / RINGS


def tumble_mesh(stem, drum_length):
    subprocess.run([a.tumble, "mesh", "drum", "--diameter", repr(D), "--length", repr(drum_length),
                    "--segments", "180", "--lifters", "8", "--lifter-height", repr(lifter),
                    "--lifter-width", repr(lifter), "--lifter-profile", "rect", "--split",
                    "--out", f"{stem}.stl"], check=True, stdout=subprocess.DEVNULL)


def triangles(path):
    data = open(path, "rb").read()
    (count,) = struct.unpack_from("<I", data, 80)
    return [struct.unpack_from("<12f", data, 84 + 50 * t) for t in range(count)]


def disc(z, nz, segments=180):
    """A fan of triangles at height z, facing nz (+1: +z), as (12 floats, dz) rows."""
    rim = [(0.5 * D * math.cos(2 * math.pi * k / segments), 0.5 * D * math.sin(2 * math.pi * k / segments))
           for k in range(segments)]
    out = []
    for k in range(segments):
        (x0, y0), (x1, y1) = rim[k], rim[(k + 1) % segments]
        a_, b_ = ((x0, y0), (x1, y1)) if nz > 0 else ((x1, y1), (x0, y0))
        out.append(((0.0, 0.0, nz, 0.0, 0.0, z, a_[0], a_[1], z, b_[0], b_[1], z), 0.0))
    return out


stem = f"{a.work}/scaling-{a.beads}"
tumble_mesh(stem + "-ring", ring)
c, s = math.cos(angle), math.sin(angle)
turn = lambda v, dz=0.0: (c * v[0] - s * v[1], s * v[0] + c * v[1], v[2] + dz)
f32 = lambda x: repr(struct.unpack("<f", struct.pack("<f", x))[0])
parts = {
    "shell": [(t, (k - 0.5 * (RINGS - 1)) * ring) for k in range(RINGS)
              for t in triangles(stem + "-ring-shell.stl")],
    # The caps are discs of the drum's radius, as tumble's (analytic) caps: fans of 180
    # triangles (tumble's meshed caps follow the lifters' outline with slivers LIGGGHTS refuses).
    "back": disc(-0.5 * length, 1.0),
    "front": disc(0.5 * length, -1.0),
}
for part, tris in parts.items():
    with open(f"{stem}-{part}.stl", "w") as out:
        out.write(f"solid {part}\n")
        for vals, dz in tris:
            n = turn(vals[0:3])
            out.write(f"facet normal {' '.join(map(f32, n))}\nouter loop\n")
            for j in range(3):
                out.write(f"vertex {' '.join(map(f32, turn(vals[3 + 3 * j:6 + 3 * j], dz)))}\n")
            out.write("endloop\nendfacet\n")
        out.write(f"endsolid {part}\n")
for part in ("shell", "back", "front"):
    os.remove(f"{stem}-ring-{part}.stl")
with open(f"{a.work}/scaling-{a.beads}.vars", "w") as f:
    f.write(f"-var datafile {a.work}/scaling-{a.beads}.data -var meshstem {a.work}/scaling-{a.beads} "
            f"-var period {2 * math.pi / omega!r} -var zcuts {slices}\n")
print(f"scaling-drum: {a.beads} beads, D = {D:.4f} m, length {length:.4f} m, "
      f"omega {omega:.4f} rad/s, angle {angle:.4f} rad -> {a.work}")
