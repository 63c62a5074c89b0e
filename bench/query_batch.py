#!/usr/bin/env python3
"""Writes a batch of bspinfo --query lines: a third each point, line trace and player-box
trace, from uniform points in a box, each move up to MOVE units per axis (docs/benchmarks.md).

usage: query_batch.py COUNT SEED MINX MINY MINZ MAXX MAXY MAXZ [MOVE] > queries.txt
"""
import random
import sys


def main(argv):
    if len(argv) not in (9, 10):
        sys.stderr.write(__doc__)
        return 2
    count, seed = int(argv[1]), int(argv[2])
    lo = [float(v) for v in argv[3:6]]
    hi = [float(v) for v in argv[6:9]]
    move = float(argv[9]) if len(argv) == 10 else 128.0
    rng = random.Random(seed)
    out = []
    for k in range(count):
        p = [rng.uniform(lo[i], hi[i]) for i in range(3)]
        q = [p[i] + rng.uniform(-move, move) for i in range(3)]
        if k % 3 == 0:
            out.append("point %.6f %.6f %.6f" % tuple(p))
        elif k % 3 == 1:
            out.append("trace %.6f %.6f %.6f %.6f %.6f %.6f" % tuple(p + q))
        else:
            out.append("box -16 -16 -24 16 16 32 %.6f %.6f %.6f %.6f %.6f %.6f" % tuple(p + q))
    sys.stdout.write("\n".join(out) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
