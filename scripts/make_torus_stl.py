#!/usr/bin/env python3
"""Writes scenes/meshes/torus.stl: a closed, outward-wound torus as binary STL (the mesh obstacle
of scenes/dam_break_mesh_obstacle.json). Usage: make_torus_stl.py [out.stl]

The torus lies in the x-z plane about the y axis: ring radius R, tube radius r, `ring` segments
round the ring and `tube` round the tube (2 ring tube triangles)."""
import math
import struct
import sys

R, r, ring, tube = 0.15, 0.06, 16, 8


def point(i, j):
    u = 2 * math.pi * (i % ring) / ring
    v = 2 * math.pi * (j % tube) / tube
    w = R + r * math.cos(v)
    return (w * math.cos(u), r * math.sin(v), w * math.sin(u))


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "scenes/meshes/torus.stl"
    triangles = []
    for i in range(ring):
        for j in range(tube):
            a, b = point(i, j), point(i + 1, j)
            c, d = point(i + 1, j + 1), point(i, j + 1)
            # Outward: (b - a) x (d - a) points away from the tube's centre line.
            triangles += [(a, d, b), (b, d, c)]
    with open(out, "wb") as f:
        f.write(b"torus R 0.15 r 0.06 (scripts/make_torus_stl.py)".ljust(80, b" "))
        f.write(struct.pack("<I", len(triangles)))
        for t in triangles:
            f.write(struct.pack("<3f", 0, 0, 0))
            for p in t:
                f.write(struct.pack("<3f", *p))
            f.write(b"\0\0")
    print(f"{out}: {len(triangles)} triangles")


if __name__ == "__main__":
    main()
