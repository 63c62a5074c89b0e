#!/usr/bin/env python3
"""bspinfo --svg-leaves as a user runs it, on the sample .map files and the shared Quake
levels (when present): the leaf polygons of a floor plan tile the part of the plan the cells'
box covers (their areas add up to it); a point inside each polygon, asked with bspinfo
--query, is in the polygon's leaf with its contents; with --svg-leaves visible each polygon's
count and title are its leaf's PVS row (a `pvs` query) and its fill is the legend's class
holding that count, and leaves without a row are unfilled.

usage: check_svg_leaves.py BSPC BSPINFO SOURCE_DIR WORK_DIR [QUAKE_MAPS_DIR]"""
import glob
import json
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

bspc, bspinfo, source, work = sys.argv[1:5]
quake = sys.argv[5] if len(sys.argv) > 5 else ""
os.makedirs(work, exist_ok=True)
SVG = "{http://www.w3.org/2000/svg}"
failures = 0


def fail(message):
    global failures
    failures += 1
    print(f"check_svg_leaves: FAIL: {message}")


def run(args, stdin=None, codes=(0,)):
    result = subprocess.run(args, capture_output=True, text=True, input=stdin)
    if result.returncode not in codes:
        fail(f"{' '.join(args)}: exit {result.returncode}: {result.stderr.strip()}")
    return result


def area(points):
    """Shoelace area of a polygon given in map coordinates (counter-clockwise positive)."""
    return 0.5 * sum(a[0] * b[1] - b[0] * a[1] for a, b in zip(points, points[1:] + points[:1]))


def interior_point(points, margin):
    """The polygon's area centroid, or None when it lies within `margin` of an edge."""
    total = area(points)
    if total <= 0:
        return None
    cx = cy = 0.0
    o = points[0]
    for a, b in zip(points[1:], points[2:]):
        t = 0.5 * ((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))
        cx += t * (o[0] + a[0] + b[0]) / 3
        cy += t * (o[1] + a[1] + b[1]) / 3
    c = (cx / total, cy / total)
    for a, b in zip(points, points[1:] + points[:1]):
        edge = ((b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2) ** 0.5
        if edge > 0 and ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])) / edge < margin:
            return None
    return c


def leaf_polygons(svg_path):
    root = ET.parse(svg_path).getroot()
    groups = {g.get("id"): g for g in root.iter(SVG + "g")}
    polygons = []
    for element in groups["leaves"].iter(SVG + "polygon"):
        # SVG y is the map's -y: back to map coordinates (and counter-clockwise from above).
        points = [(float(x), -float(y)) for x, y in (pair.split(",") for pair in element.get("points").split())]
        title = element.find(SVG + "title")
        polygons.append({"leaf": int(element.get("data-leaf")), "contents": element.get("data-contents"),
                         "visible": element.get("data-visible"), "fill": element.get("fill"),
                         "title": title.text if title is not None else "", "points": points})
    return root, polygons


def check(map_path):
    name = os.path.basename(map_path).replace(".", "_")
    gbsp = f"{work}/{name}.gbsp"
    compiled = run([bspc, map_path, "-o", gbsp, "-q", "--allow-leak", "--vis", "fast"])
    if compiled.returncode != 0:
        return
    stats = json.loads(run([bspinfo, gbsp, "--json"]).stdout)
    box = stats["volume_box"]
    has_vis = stats["pvs"]["mode"] != "none"
    for mode in ["contents", "visible"] if has_vis else ["contents"]:
        svg_path = f"{work}/{name}.{mode}.svg"
        run([bspinfo, gbsp, "--svg", svg_path, "--svg-leaves", mode, "-q"])
        root, polygons = leaf_polygons(svg_path)
        what = f"{name} --svg-leaves {mode}"
        if not polygons:
            fail(f"{what}: no leaf polygon")
            continue
        cut = float(root.get("data-cut-height"))
        min_x, min_y, max_x, max_y = map(float, root.get("data-level-bounds").split())
        margin = 0.05 * max(max_x - min_x, max_y - min_y)
        # The plan area (the level's bounds and the picture's margin) where the cells' box covers it.
        width = min(max_x + margin, box["max"][0]) - max(min_x - margin, box["min"][0])
        height = min(max_y + margin, box["max"][1]) - max(min_y - margin, box["min"][1])
        drawn = sum(area(p["points"]) for p in polygons)
        if abs(drawn - width * height) > 1e-4 * width * height:
            fail(f"{what}: the leaf polygons cover {drawn}, the plan's part of the box {width * height}")
        leaves = [p["leaf"] for p in polygons]
        if len(set(leaves)) != len(leaves):
            fail(f"{what}: a leaf is drawn twice")
        # A point inside each polygon, at the cut height, asked of the file.
        size = max(max_x - min_x, max_y - min_y, 1.0)
        asked = []
        for p in polygons:
            c = interior_point(p["points"], 1e-4 * size)
            if c is not None:
                asked.append((p, c))
        if len(asked) < 0.8 * len(polygons):
            fail(f"{what}: only {len(asked)} of {len(polygons)} polygons have a clear interior point")
        kind = "pvs" if mode == "visible" else "point"
        queries = "".join(f"{kind} {x!r} {y!r} {cut!r}\n" for _, (x, y) in asked)
        answers = [json.loads(line) for line in run([bspinfo, gbsp, "--query", "-"], stdin=queries).stdout.splitlines()]
        if len(answers) != len(asked):
            fail(f"{what}: {len(answers)} answers to {len(asked)} queries")
            continue
        classes = {}
        for group in root.iter(SVG + "g"):
            if group.get("data-visible-class"):
                first, last = map(int, group.get("data-visible-class").split())
                classes[(first, last)] = group.find(SVG + "rect").get("fill")
        wrong = 0
        for (p, (x, y)), answer in zip(asked, answers):
            if answer["leaf"] != p["leaf"]:
                wrong += 1
                if wrong <= 3:
                    fail(f"{what}: ({x}, {y}, {cut}) inside leaf {p['leaf']}'s polygon is in leaf {answer['leaf']}")
                continue
            if mode == "contents":
                if answer["contents"] != p["contents"] or not p["title"].startswith(f"leaf {p['leaf']}: {p['contents']}"):
                    fail(f"{what}: leaf {p['leaf']} is {answer['contents']}, drawn as {p['contents']} ({p['title']})")
                if answer.get("outside", False) != (p["fill"] == "url(#outside-hatch)"):
                    fail(f"{what}: leaf {p['leaf']}: outside {answer.get('outside', False)}, fill {p['fill']}")
                continue
            if not answer["inside"]:
                if p["fill"] != "none" or p["visible"] is not None:
                    fail(f"{what}: leaf {p['leaf']} has no PVS row but is filled {p['fill']}")
                continue
            count = answer["count"]
            if p["visible"] != str(count) or f"sees {count} lea" not in p["title"]:
                fail(f"{what}: leaf {p['leaf']} sees {count} leaves, drawn as {p['visible']} ({p['title']})")
            holding = [fill for (first, last), fill in classes.items() if first <= count <= last]
            if holding != [p["fill"]]:
                fail(f"{what}: leaf {p['leaf']} sees {count} leaves, filled {p['fill']}, legend classes {classes}")
        print(f"check_svg_leaves: {what}: {len(polygons)} leaf polygons, {len(asked)} asked, "
              f"{wrong} in another leaf")


maps = [f"{source}/maps/hall.map", f"{source}/maps/door.map"]
if quake and os.path.isdir(quake):
    maps += sorted(glob.glob(f"{quake}/*.map"))
for path in maps:
    check(path)
if failures:
    print(f"check_svg_leaves: {failures} failure(s)")
    sys.exit(1)
print("check_svg_leaves: ok")
