#!/usr/bin/env python3
"""Rewrite an STL file (binary or ASCII) as ASCII STL.

LIGGGHTS 3.8 `fix mesh/surface` reads only ASCII STL (its documentation: "To date, only ASCII
STL and VTK files can be read (binary is not supported)"); tumble's geometry/*.stl are binary.
The coordinates are written with 9 significant digits, which reproduce the binary file's
float32 values exactly, so both codes see bit-identical vertices. Facet normals are copied
(LIGGGHTS recomputes them from the vertices anyway).

Python 3 standard library only.

    python3 bench/liggghts/stl2ascii.py geometry/xu2010-drum-shell.stl shell.stl
"""

import os
import struct
import sys


def read_binary(data, path):
    if len(data) < 84:
        raise SystemExit(f"{path}: too short for a binary STL ({len(data)} bytes)")
    (count,) = struct.unpack_from("<I", data, 80)
    if len(data) != 84 + 50 * count:
        raise SystemExit(f"{path}: binary STL says {count} triangles, which needs {84 + 50 * count} bytes, "
                         f"the file has {len(data)}")
    facets = []
    for k in range(count):
        v = struct.unpack_from("<12f", data, 84 + 50 * k)
        facets.append((v[0:3], v[3:6], v[6:9], v[9:12]))
    return facets


def read_ascii(text, path):
    facets = []
    normal, verts = None, []
    for lineno, line in enumerate(text.splitlines(), start=1):
        w = line.split()
        if not w:
            continue
        if w[0] == "facet" and len(w) == 5 and w[1] == "normal":
            normal, verts = tuple(float(c) for c in w[2:5]), []
        elif w[0] == "vertex" and len(w) == 4:
            verts.append(tuple(float(c) for c in w[1:4]))
        elif w[0] == "endfacet":
            if normal is None or len(verts) != 3:
                raise SystemExit(f"{path}:{lineno}: facet without a normal and 3 vertices")
            facets.append((normal, verts[0], verts[1], verts[2]))
            normal, verts = None, []
    return facets


def read_stl(path):
    with open(path, "rb") as f:
        data = f.read()
    # A binary STL may also start with "solid"; trust the size check first.
    if len(data) >= 84:
        (count,) = struct.unpack_from("<I", data, 80)
        if len(data) == 84 + 50 * count:
            return read_binary(data, path)
    if data.lstrip().startswith(b"solid"):
        facets = read_ascii(data.decode("ascii", errors="replace"), path)
        if facets:
            return facets
    return read_binary(data, path)


def main(argv):
    if len(argv) != 3:
        raise SystemExit(f"usage: {os.path.basename(argv[0])} IN.stl OUT.stl")
    src, dst = argv[1], argv[2]
    facets = read_stl(src)
    if not facets:
        raise SystemExit(f"{src}: no triangles")
    name = os.path.splitext(os.path.basename(src))[0]
    g = lambda v: " ".join(f"{c:.9g}" for c in v)  # noqa: E731
    lines = [f"solid {name}"]
    for n, a, b, c in facets:
        lines.append(f"  facet normal {g(n)}")
        lines.append("    outer loop")
        for v in (a, b, c):
            lines.append(f"      vertex {g(v)}")
        lines.append("    endloop")
        lines.append("  endfacet")
    lines.append(f"endsolid {name}")
    with open(dst, "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"{dst}: {len(facets)} triangles from {src}", file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv)
