#!/usr/bin/env python3
"""bspinfo --svg at level scale: for real levels (the Quake levels, when present) and the
bundled maps, the SVG's view box holds the level's bounds (every fragment's x and y, read
back from bspinfo --draw-order --json), every splitting line lies inside those bounds, every
drawn fragment lies inside the view box, and the picture states its cut height, scale and
grid.

usage: check_svg.py BSPC BSPINFO SOURCE_DIR WORK_DIR [QUAKE_MAPS_DIR]"""
import json
import os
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
    print(f"check_svg: FAIL: {message}")


def run(args):
    result = subprocess.run(args, capture_output=True, text=True)
    if result.returncode != 0:
        fail(f"{' '.join(args)}: exit {result.returncode}: {result.stderr.strip()}")
    return result.stdout


def points_of(element):
    """The (x, y) points, in SVG coordinates, of a line, polyline or polygon."""
    if element.tag == SVG + "line":
        return [(float(element.get("x1")), float(element.get("y1"))), (float(element.get("x2")), float(element.get("y2")))]
    return [tuple(map(float, pair.split(","))) for pair in element.get("points").split()]


def check(map_path, extra=()):
    name = os.path.basename(map_path).replace(".", "_")
    gbsp, svg_path = f"{work}/{name}.gbsp", f"{work}/{name}.svg"
    run([bspc, map_path, "-o", gbsp, "-q", *extra])
    run([bspinfo, gbsp, "--svg", svg_path, "-q"])
    order = json.loads(run([bspinfo, gbsp, "--draw-order", "0,0,0", "--json"]))
    xs = [v[0] for p in order["polygons"] for v in p["vertices"]]
    ys = [v[1] for p in order["polygons"] for v in p["vertices"]]
    min_x, max_x, min_y, max_y = min(xs), max(xs), min(ys), max(ys)
    # The picture's y is the map's -y.
    tolerance = 1e-6 * max(max_x - min_x, max_y - min_y, 1.0)
    root = ET.parse(svg_path).getroot()
    vx, vy, vw, vh = map(float, root.get("viewBox").split())
    if not (vx <= min_x and vx + vw >= max_x and vy <= -max_y and vy + vh >= -min_y):
        fail(f"{name}: the view box {vx} {vy} {vw} {vh} does not hold the level's bounds "
             f"x {min_x}..{max_x}, y {min_y}..{max_y}")
    width, height = float(root.get("width")), float(root.get("height"))
    if abs(width / height - vw / vh) > 0.01 * vw / vh:
        fail(f"{name}: width × height {width} × {height} does not keep the view box's proportions")

    def inside_level(x, y):
        return (min_x - tolerance <= x <= max_x + tolerance) and (min_y - tolerance <= -y <= max_y + tolerance)

    groups = {g.get("id"): g for g in root.iter(SVG + "g")}
    lines = list(groups["planes"].iter(SVG + "line")) if "planes" in groups else []
    outside = [line for line in lines if not all(inside_level(x, y) for x, y in points_of(line))]
    if outside:
        fail(f"{name}: {len(outside)} of {len(lines)} splitting lines leave the level's bounds, the first: "
             f"{ET.tostring(outside[0], encoding='unicode')[:200]}")
    drawn = list(groups["fragments"].iter(SVG + "polygon")) + list(groups["walls"].iter(SVG + "polyline"))
    if not drawn:
        fail(f"{name}: no fragment is drawn")
    for element in drawn:
        if not all(vx <= x <= vx + vw and vy <= y <= vy + vh for x, y in points_of(element)):
            fail(f"{name}: a fragment leaves the view box: {ET.tostring(element, encoding='unicode')[:200]}")
            break
        title = element.find(SVG + "title")
        if title is None or "brush \"" not in title.text or " face " not in title.text:
            fail(f"{name}: a fragment's tooltip does not name its brush and face: {title.text if title is not None else ''}")
            break
    # The default cut: 16 above the first info_player_start, else halfway up the level.
    entities = json.loads(run([bspinfo, gbsp, "--entities"]))["entities"]
    starts = [e for e in entities if e["classname"] == "info_player_start"]
    zs = [v[2] for p in order["polygons"] for v in p["vertices"]]
    expected_cut = starts[0]["origin"][2] + 16 if starts else (min(zs) + max(zs)) / 2
    if abs(float(root.get("data-cut-height")) - expected_cut) > 1e-9 * max(1.0, abs(expected_cut)):
        fail(f"{name}: the default cut is {root.get('data-cut-height')}, expected {expected_cut}"
             f" ({'16 above the player start' if starts else 'halfway up'})")
    caption = " ".join(t.text or "" for t in groups["caption"].iter(SVG + "text"))
    for needle in ["cut at z = " + root.get("data-cut-height"), "scale: 1 map unit = ", "grid every "]:
        if needle not in caption:
            fail(f"{name}: the caption does not say '{needle}': {caption}")
    if not list(groups["grid"].iter(SVG + "text")):
        fail(f"{name}: the grid has no coordinate labels")
    print(f"check_svg: {name}: {len(drawn)} fragments, {len(lines)} splitting lines, view box {vx:g} {vy:g} {vw:g} {vh:g},"
          f" cut at z = {root.get('data-cut-height')}{' (player start + 16)' if starts else ''}")


check(f"{source}/maps/seed_example.obj")
check(f"{source}/maps/hall.obj")
check(f"{source}/maps/hall.map")
if quake:
    for level in ["qbspfeatures.obj", "q1_mountain.obj", "qbspfeatures.map"]:
        if os.path.exists(f"{quake}/{level}"):
            check(f"{quake}/{level}")
        else:
            print(f"check_svg: {quake}/{level} is absent; skipped")
print(f"check_svg: {failures} failure(s)")
sys.exit(1 if failures else 0)
