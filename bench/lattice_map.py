#!/usr/bin/env python3
"""lattice_map.py: a sealed hall holding an N x N x N lattice of floating cubes, as a Quake .map
(the worst case the vis stages meet: every cube's faces cut the open space, and almost every
cell sees almost every other).

  bench/lattice_map.py N [--spacing 64] [--size 16] > lattice.map
"""
import argparse


def box(x0, y0, z0, x1, y1, z1, texture='wall'):
    face = '( %g %g %g ) ( %g %g %g ) ( %g %g %g ) ' + texture + ' 0 0 0 1 1\n'
    return ('{\n' + face % (x0, 0, 0, x0, 1, 0, x0, 0, 1) + face % (x1, 0, 0, x1, 0, 1, x1, 1, 0) +
            face % (0, y0, 0, 0, y0, 1, 1, y0, 0) + face % (0, y1, 0, 1, y1, 0, 0, y1, 1) +
            face % (0, 0, z0, 1, 0, z0, 0, 1, z0) + face % (0, 0, z1, 0, 1, z1, 1, 0, z1) + '}\n')


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('n', type=int)
    ap.add_argument('--spacing', type=float, default=64.0)
    ap.add_argument('--size', type=float, default=16.0)
    args = ap.parse_args()
    n, s, c = args.n, args.spacing, args.size
    extent = n * s + s
    wall = 16.0
    out = ['{\n"classname" "worldspawn"\n']
    # The hall's six walls, then the cubes.
    out.append(box(-wall, -wall, -wall, extent + wall, extent + wall, 0))
    out.append(box(-wall, -wall, extent, extent + wall, extent + wall, extent + wall))
    out.append(box(-wall, -wall, 0, 0, extent + wall, extent))
    out.append(box(extent, -wall, 0, extent + wall, extent + wall, extent))
    out.append(box(0, -wall, 0, extent, 0, extent))
    out.append(box(0, extent, 0, extent, extent + wall, extent))
    for i in range(n):
        for j in range(n):
            for k in range(n):
                x, y, z = s + i * s, s + j * s, s + k * s
                out.append(box(x, y, z, x + c, y + c, z + c, 'cube'))
    out.append('}\n{\n"classname" "info_player_start"\n"origin" "%g %g %g"\n}\n' % (s / 2, s / 2, s / 2))
    print(''.join(out), end='')


if __name__ == '__main__':
    main()
