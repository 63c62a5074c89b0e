#!/usr/bin/env python3
"""pvs_tightness.py: how tight a compiled level's PVS is, measured without trusting its leaves.

  bench/pvs_tightness.py --map LEVEL.map --gbsp [LABEL=]LEVEL.gbsp [--gbsp ...] \\
      --bspinfo build/tools/bspinfo [--pairs 4000] [--seed 1] [--json OUT.json]

Method:
 1. The .map is read here (its own small parser: brushes as the intersection of their faces'
    half-spaces, the Quake rule for a face's plane from its three points). Brushes that block
    sight: the solid and sky brushes of worldspawn, func_group and func_detail/func_detail_wall
    (by texture: '*' liquids, sky*, clip, trigger, hint, skip and origin faces; Quake 2 content
    flags where a face has them). Liquids, clip, trigger, hint, skip, origin brushes and every
    other brush entity do not block.
 2. Points: uniform in the bounds of the blocking brushes, from --seed; a point is kept when it
    lies in no blocking brush (brute force) and in a leaf of the level that has a PVS row (the
    first --gbsp file's `pvs` query: inside the sealed level). Points 2i and 2i+1 make pair i.
 3. Truth: the segment between a pair crosses no blocking brush (brute force: the segment
    clipped by each candidate brush's half-spaces; a bounding-volume tree only picks the
    candidates).
 4. Each PVS's answer: `visible A B` through bspinfo --query.
Printed per file: P(visible), P(line of sight), looseness = P(visible) / P(LOS) (1.0 is a
perfect PVS), conservativeness failures (sight but not visible: must be 0), P(visible | no LOS).
"""
import argparse
import json
import random
import re
import subprocess
import sys
import time

# ---------------------------------------------------------------- the .map

TOKEN = re.compile(r'"[^"]*"|//[^\n]*|[{}()\[\]]|[^\s{}()\[\]"]+')


def parse_map(text):
    """Entities as (keys, brushes); a brush is a list of (p0, p1, p2, texture, flags or None)."""
    tokens = [t for t in TOKEN.findall(text) if not t.startswith('//')]
    entities, i = [], 0
    while i < len(tokens):
        if tokens[i] != '{':
            raise ValueError('expected { at token %d' % i)
        i += 1
        keys, brushes = {}, []
        while tokens[i] != '}':
            if tokens[i].startswith('"'):
                keys[tokens[i][1:-1]] = tokens[i + 1][1:-1]
                i += 2
                continue
            i += 1  # the brush's {
            faces = []
            while tokens[i] != '}':
                points = []
                for _ in range(3):
                    points.append(tuple(float(tokens[i + k]) for k in (1, 2, 3)))
                    i += 5  # ( x y z )
                texture = tokens[i]
                i += 1
                numbers, valve = [], False
                while i < len(tokens) and tokens[i] not in ('(', '}'):
                    if tokens[i] in ('[', ']'):
                        valve = True
                    else:
                        numbers.append(tokens[i])
                    i += 1
                # Offsets, rotation, scales (Valve 220: two axes of four, rotation, scales);
                # Quake 2 then adds contents, surface flags and a value.
                extra = numbers[11 if valve else 5:]
                flags = tuple(int(float(n)) for n in extra[:2]) if len(extra) >= 2 else None
                faces.append((points[0], points[1], points[2], texture, flags))
            i += 1
            brushes.append(faces)
        i += 1
        entities.append((keys, brushes))
    return entities


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def blocks(faces, classname):
    """Whether a brush blocks sight (the Quake rule, by textures and Quake 2 flags)."""
    if classname not in ('worldspawn', 'func_group', 'func_detail', 'func_detail_wall'):
        return False
    kinds = set()
    for _, _, _, texture, flags in faces:
        name = texture.split('/')[-1].lower()
        if flags is not None and flags[0] & (0x08 | 0x10 | 0x20 | 0x10000 | 0x20000 | 0x40000000):
            kinds.add('nonsolid')
        elif flags is not None and flags[1] & 0x300:
            kinds.add('skip')
        elif name.startswith('*') or name.startswith('!'):
            kinds.add('liquid')
        elif name in ('origin', 'trigger', 'hint', 'skip') or name.endswith('clip'):
            kinds.add(name if not name.endswith('clip') else 'clip')
        else:
            kinds.add('solid')
    if kinds == {'skip'}:
        return True  # a brush of only skip faces is a solid that is never drawn (as qbsp keeps it)
    return 'solid' in kinds and not kinds & {'origin', 'clip', 'trigger', 'liquid', 'nonsolid'}


class Brush:
    def __init__(self, faces):
        self.planes = []
        for p0, p1, p2, _, _ in faces:
            n = cross(sub(p0, p1), sub(p2, p1))
            length = dot(n, n) ** 0.5
            if length == 0:
                continue
            n = (n[0] / length, n[1] / length, n[2] / length)
            self.planes.append((n, dot(n, p0)))  # inside: n.x < d
        self.lo, self.hi = self._bounds()

    def _bounds(self):
        # The corners: every three planes meeting inside all the others.
        pts = []
        planes = self.planes
        for a in range(len(planes)):
            for b in range(a + 1, len(planes)):
                for c in range(b + 1, len(planes)):
                    (n1, d1), (n2, d2), (n3, d3) = planes[a], planes[b], planes[c]
                    det = dot(n1, cross(n2, n3))
                    if abs(det) < 1e-12:
                        continue
                    x = tuple((d1 * cross(n2, n3)[k] + d2 * cross(n3, n1)[k] + d3 * cross(n1, n2)[k]) / det
                              for k in range(3))
                    if all(dot(n, x) <= d + 1e-6 for n, d in planes):
                        pts.append(x)
        if not pts:
            return (0, 0, 0), (-1, -1, -1)
        return tuple(min(p[k] for p in pts) for k in range(3)), tuple(max(p[k] for p in pts) for k in range(3))

    def contains(self, p):
        return all(dot(n, p) < d - 1e-6 for n, d in self.planes)

    def crosses(self, a, b):
        """Whether the open segment a-b passes through the brush's interior."""
        t0, t1 = 0.0, 1.0
        ab = sub(b, a)
        for n, d in self.planes:
            da, dab = dot(n, a) - d, dot(n, ab)
            if abs(dab) < 1e-15:
                if da >= -1e-6:
                    return False
                continue
            t = -da / dab
            if dab < 0:
                t0 = max(t0, t)
            else:
                t1 = min(t1, t)
            if t0 >= t1 - 1e-9:
                return False
        return True


class Tree:
    """A bounding-volume tree over brushes, for the segment's candidates."""

    def __init__(self, brushes):
        self.root = self._build(brushes)

    def _build(self, items):
        lo = tuple(min(b.lo[k] for b in items) for k in range(3))
        hi = tuple(max(b.hi[k] for b in items) for k in range(3))
        if len(items) <= 4:
            return (lo, hi, items, None, None)
        axis = max(range(3), key=lambda k: hi[k] - lo[k])
        items = sorted(items, key=lambda b: b.lo[axis] + b.hi[axis])
        half = len(items) // 2
        return (lo, hi, None, self._build(items[:half]), self._build(items[half:]))

    @staticmethod
    def _hits_box(a, inv, lo, hi):
        t0, t1 = 0.0, 1.0
        for k in range(3):
            if inv[k] is None:
                if a[k] < lo[k] or a[k] > hi[k]:
                    return False
                continue
            ta, tb = (lo[k] - a[k]) * inv[k], (hi[k] - a[k]) * inv[k]
            if ta > tb:
                ta, tb = tb, ta
            t0, t1 = max(t0, ta), min(t1, tb)
            if t0 > t1:
                return False
        return True

    def blocked(self, a, b):
        ab = sub(b, a)
        inv = tuple(1.0 / ab[k] if ab[k] != 0 else None for k in range(3))
        stack = [self.root]
        while stack:
            lo, hi, items, left, right = stack.pop()
            if not self._hits_box(a, inv, lo, hi):
                continue
            if items is not None:
                if any(brush.crosses(a, b) for brush in items):
                    return True
            else:
                stack.append(left)
                stack.append(right)
        return False

    def inside_any(self, p):
        stack = [self.root]
        while stack:
            lo, hi, items, left, right = stack.pop()
            if any(p[k] < lo[k] or p[k] > hi[k] for k in range(3)):
                continue
            if items is not None:
                if any(brush.contains(p) for brush in items):
                    return True
            else:
                stack.append(left)
                stack.append(right)
        return False


# ---------------------------------------------------------------- gbsp's answers


def queries(bspinfo, gbsp, lines):
    text = ''.join(line + '\n' for line in lines)
    result = subprocess.run([bspinfo, gbsp, '--query', '-'], input=text, capture_output=True, text=True)
    if result.returncode != 0:
        raise SystemExit('%s --query failed (%d): %s' % (bspinfo, result.returncode, result.stderr[-2000:]))
    return [json.loads(line) for line in result.stdout.splitlines()]


def fmt(p):
    return '%.6g %.6g %.6g' % p


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--map', required=True)
    ap.add_argument('--gbsp', action='append', required=True, help='[LABEL=]FILE (repeatable)')
    ap.add_argument('--bspinfo', required=True)
    ap.add_argument('--pairs', type=int, default=4000)
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--json')
    args = ap.parse_args()
    files = [(g.split('=', 1) if '=' in g else (g.rsplit('/', 1)[-1], g)) for g in args.gbsp]

    start = time.time()
    entities = parse_map(open(args.map, encoding='latin-1').read())
    brushes = []
    for keys, entity_brushes in entities:
        classname = keys.get('classname', '')
        for faces in entity_brushes:
            if blocks(faces, classname):
                brush = Brush(faces)
                if brush.lo[0] <= brush.hi[0]:
                    brushes.append(brush)
    if not brushes:
        raise SystemExit('%s: no blocking brushes' % args.map)
    tree = Tree(brushes)
    lo = tuple(min(b.lo[k] for b in brushes) for k in range(3))
    hi = tuple(max(b.hi[k] for b in brushes) for k in range(3))

    # Points in the level's empty space, in batches until there are enough.
    rng = random.Random(args.seed)
    points, drawn = [], 0
    while len(points) < 2 * args.pairs and drawn < 400 * args.pairs:
        batch = []
        while len(batch) < 4 * args.pairs:
            p = tuple(lo[k] + (hi[k] - lo[k]) * rng.random() for k in range(3))
            drawn += 1
            if not tree.inside_any(p):
                batch.append(p)
        answers = queries(args.bspinfo, files[0][1], ['pvs ' + fmt(p) for p in batch])
        points += [p for p, a in zip(batch, answers) if a.get('inside')]
    points = points[:2 * args.pairs]
    pairs = [(points[2 * i], points[2 * i + 1]) for i in range(len(points) // 2)]
    sight = [not tree.blocked(a, b) for a, b in pairs]
    los_seconds = time.time() - start

    report = {'map': args.map, 'pairs': len(pairs), 'points_drawn': drawn, 'p_los': sum(sight) / len(pairs),
              'files': {}, 'seconds_los': round(los_seconds, 2)}
    for label, path in files:
        answers = queries(args.bspinfo, path, ['visible %s %s' % (fmt(a), fmt(b)) for a, b in pairs])
        visible = [a['visible'] for a in answers]
        failures = sum(1 for s, v in zip(sight, visible) if s and not v)
        hidden = [v for s, v in zip(sight, visible) if not s]
        p_visible = sum(visible) / len(pairs)
        report['files'][label] = {
            'p_visible': p_visible,
            'looseness': p_visible / report['p_los'] if report['p_los'] else None,
            'failures': failures,
            'p_visible_given_no_los': sum(hidden) / len(hidden) if hidden else None,
        }
    if args.json:
        with open(args.json, 'w') as out:
            json.dump(report, out, indent=1)
    print('%-28s %8s %9s %9s %13s' % (args.map.rsplit('/', 1)[-1], 'P', 'P/P(LOS)', 'failures', 'P(vis|noLOS)'))
    print('%-28s %8.4f' % ('line of sight (truth)', report['p_los']))
    for label, r in report['files'].items():
        print('%-28s %8.4f %9.3f %9d %13.4f' % (label, r['p_visible'], r['looseness'], r['failures'],
                                                 r['p_visible_given_no_los'] or 0.0))
    return 0 if all(r['failures'] == 0 for r in report['files'].values()) else 1


if __name__ == '__main__':
    sys.exit(main())
