#!/usr/bin/env python3
"""Writes an OBJ scene of many closed non-convex meshes for timing leaf contents
(docs/benchmarks.md): an N x N grid of bumpy triangle-mesh spheres ("statues") and L-shaped
blocks on a floor slab. Usage: mesh_scene.py N OUTPUT.obj [RINGS SEGMENTS]"""
import math
import sys


def main():
    n = int(sys.argv[1])
    out = open(sys.argv[2], "w")
    rings = int(sys.argv[3]) if len(sys.argv) > 3 else 12
    segments = int(sys.argv[4]) if len(sys.argv) > 4 else 20
    count = 0  # vertices written so far (OBJ indices are global, from 1)

    def write(name, points, faces):
        nonlocal count
        out.write(f"o {name}\n")
        for p in points:
            out.write("v %.6f %.6f %.6f\n" % p)
        for f in faces:
            out.write("f " + " ".join(str(count + 1 + i) for i in f) + "\n")
        count += len(points)

    size = 4.0 * n
    write("floor", [(-1, -1, -1), (size + 1, -1, -1), (size + 1, size + 1, -1), (-1, size + 1, -1),
                    (-1, -1, 0), (size + 1, -1, 0), (size + 1, size + 1, 0), (-1, size + 1, 0)],
          [(3, 2, 1, 0), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)])
    for i in range(n):
        for j in range(n):
            cx, cy = 4.0 * i + 2.0, 4.0 * j + 2.0
            if (i + j) % 2 == 0:
                # A bumpy sphere: radius 1.5 ± 0.45 in lobes, poles as fans.
                cz = 2.0
                points = [(cx, cy, cz + 1.5)]
                for r in range(1, rings):
                    theta = math.pi * r / rings
                    for s in range(segments):
                        phi = 2 * math.pi * s / segments
                        radius = 1.5 * (1 + 0.3 * math.sin(3 * phi + i) * math.sin(2 * theta))
                        points.append((cx + radius * math.sin(theta) * math.cos(phi),
                                       cy + radius * math.sin(theta) * math.sin(phi), cz + radius * math.cos(theta)))
                points.append((cx, cy, cz - 1.5))
                south = len(points) - 1

                def ring(r, s):
                    return 1 + (r - 1) * segments + s % segments
                faces = [(0, ring(1, s), ring(1, s + 1)) for s in range(segments)]
                for r in range(1, rings - 1):
                    for s in range(segments):
                        faces.append((ring(r, s), ring(r + 1, s), ring(r + 1, s + 1)))
                        faces.append((ring(r, s), ring(r + 1, s + 1), ring(r, s + 1)))
                faces += [(south, ring(rings - 1, s + 1), ring(rings - 1, s)) for s in range(segments)]
                write(f"statue_{i}_{j}", points, faces)
            else:
                # An L prism: its two L-shaped caps and six sides.
                outline = [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]
                points = [(cx - 1 + x, cy - 1 + y, 0.5) for x, y in outline] + \
                         [(cx - 1 + x, cy - 1 + y, 2.5) for x, y in outline]
                faces = [tuple(reversed(range(6))), tuple(range(6, 12))]
                faces += [(k, (k + 1) % 6, (k + 1) % 6 + 6, k + 6) for k in range(6)]
                write(f"L_{i}_{j}", points, faces)


if __name__ == "__main__":
    main()
