#!/usr/bin/env python3
"""The viewer page (bspinfo --html, docs/viewer.md) in a real browser: headless Chromium
(tests/browser/chromium.py) opens the page of each level and checks what it shows against what
the tools say.

For every level:
  - the page loads without a console error, an exception or a failed request, and asks for no
    URL but its own (everything is inline);
  - its screenshot is not blank (the view shows many colours, not only the background);
  - from eyes inside the level, looking four ways: the page's draw order is the one
    `bspinfo --draw-order` prints, and its painter's-order view (the first k polygons of the order
    painted without a depth test) and its depth-buffer view (the same polygons with the depth
    test) are the same image, polygon id for polygon id, at several k, and the two halves of the
    canvas as shown are the same pixels;
  - a click on a face selects the polygon the page's id image has at that pixel, and the panel
    names its brush and source polygon as `bspinfo --draw-order --json` does; a trace along the
    pixel's ray (`bspinfo --query`) ends on that polygon's plane;
  - left alone, the page does nothing: no timer, no network, no animation frame once idle; a held
    movement key runs frames that stop when it is released.
With a PVS: the camera's leaf and its visible leaves are those `bspinfo --query` gives for the
eye (point, pvs), the "hide" option culls exactly the fragments none of whose faced leaves is
visible, and every culled fragment's front point lies in a leaf the query says is not visible,
every fragment whose front point lies in a visible leaf is drawn; culled fragments are absent from
the id image; "dim" keeps every id.
With a leak (a level written with --allow-leak, its .pts beside it): the page has the point
file's points, starts the camera just above its first point, and draws the red line, which is
absent with the leak toggled off.

usage: viewer_test.py BSPC BSPINFO SOURCE_DIR WORK_DIR bundled|levels [LEVELS_DIR]
Exit 77 (skipped) without Chromium, or for `levels` without LEVELS_DIR."""
import base64
import json
import math
import os
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import chromium  # noqa: E402

bspc, bspinfo, source, work, which = sys.argv[1:6]
levels_dir = sys.argv[6] if len(sys.argv) > 6 else ""
failures = 0
WIDTH, HEIGHT = 800, 450
BACKGROUND = (27, 29, 34)  # kBackground in viewer.js, as bytes
KNIGHTS_ENTS = ["--entities", os.path.join(source, "maps/knights/knights.ents.json")]


def fail(message):
    global failures
    failures += 1
    print(f"viewer_test: FAIL: {message}", flush=True)


CLOCK = [time.monotonic()]


def lap(what, report):
    now = time.monotonic()
    if os.environ.get("GBSP_VIEWER_TIMES"):
        report.append(f"[{what} {now - CLOCK[0]:.1f} s]")
    CLOCK[0] = now


def note(message):
    print(f"viewer_test: {message}", flush=True)


def run(*args, stdin=None):
    result = subprocess.run(args, capture_output=True, text=True, input=stdin)
    if result.returncode != 0:
        raise RuntimeError(f"{' '.join(args)}: exit {result.returncode}\n{result.stderr}")
    return result.stdout


def queries(gbsp, lines):
    out = run(bspinfo, gbsp, "--query", "-", stdin="\n".join(lines) + "\n")
    return [json.loads(line) for line in out.splitlines()]


# ---- the levels ------------------------------------------------------------------------------

def knights_open(folder):
    """The knights demo without its sky ceiling: it leaks through the top (docs/cli.md)."""
    path = os.path.join(folder, "knights_open.obj")
    with open(os.path.join(source, "maps/knights/knights.obj")) as f, open(path, "w") as out:
        skip = False
        for line in f:
            if line.startswith("o "):
                skip = line.split()[1] == "sky_ceiling"
            if not skip:
                out.write(line)
    return path


# (name, input, bspc options, tier): tier 2 gets every check; tier 1 the load, the screenshot and
# the draw order from one eye; tier 0 the load and the screenshot (the glTF forms of a map that
# another tier covers).
if which == "bundled":
    LEVELS = [
        ("hall_obj", os.path.join(source, "maps/hall.obj"), [], 2),
        ("hall_map", os.path.join(source, "maps/hall.map"), [], 2),
        ("door_map", os.path.join(source, "maps/door.map"), [], 2),
        ("knights", os.path.join(source, "maps/knights/knights.obj"), KNIGHTS_ENTS, 2),
        ("knights_open", None, KNIGHTS_ENTS + ["--allow-leak"], 2),
        ("seed_example", os.path.join(source, "maps/seed_example.obj"), [], 1),
    ]
    for name in sorted(os.listdir(os.path.join(source, "maps/gltf"))):
        if name.endswith((".gltf", ".glb")) or name.endswith(".tri.obj"):
            tier = 1 if name in ("hall.gltf", "seed_example.glb") else 0
            LEVELS.append(("gltf_" + name.replace(".", "_"), os.path.join(source, "maps/gltf", name), [], tier))
else:
    if not levels_dir or not os.path.isdir(levels_dir):
        print("viewer_test: the shared levels are absent; skipped")
        sys.exit(77)
    LEVELS = [(m, os.path.join(levels_dir, m + ".map"), [], 2)
              for m in ("qbspfeatures", "q1_mountain", "retrojam1_ericw", "hl_basic", "q2_liquids")]
    # The levels' OBJ forms, with their point entities.
    LEVELS += [(m + "_obj", os.path.join(levels_dir, m + ".obj"),
                ["--entities", os.path.join(levels_dir, m + ".entities.json")], 0)
               for m in ("qbspfeatures", "q1_mountain", "retrojam1_ericw")]

if os.environ.get("GBSP_VIEWER_ONLY"):
    LEVELS = [level for level in LEVELS if level[0] in os.environ["GBSP_VIEWER_ONLY"].split(",")]

# The levels whose page is left alone for a while (the check takes seconds, and is the same on
# every page).
IDLE_CHECKED = {"hall_map", "knights_open", "retrojam1_ericw"}

# Counts every way a page could keep working or reach out, from before its own script runs.
INSTRUMENT = """
(() => {
  const calls = {raf: 0, timeout: 0, interval: 0, fetch: 0, xhr: 0, websocket: 0, eventsource: 0, beacon: 0, worker: 0};
  window.__gbspCalls = calls;
  const wrap = (object, name, key) => {
    const original = object[name];
    if (typeof original !== 'function') return;
    object[name] = function (...args) { ++calls[key]; return original.apply(this, args); };
  };
  wrap(window, 'requestAnimationFrame', 'raf');
  wrap(window, 'setTimeout', 'timeout');
  wrap(window, 'setInterval', 'interval');
  wrap(window, 'fetch', 'fetch');
  wrap(XMLHttpRequest.prototype, 'open', 'xhr');
  wrap(navigator, 'sendBeacon', 'beacon');
  for (const [name, key] of [['WebSocket', 'websocket'], ['EventSource', 'eventsource'], ['Worker', 'worker']]) {
    const Original = window[name];
    if (!Original) continue;
    window[name] = function (...args) { ++calls[key]; return new Original(...args); };
  }
})();
"""


# ---- geometry ---------------------------------------------------------------------------------

def newell(points):
    n = [0.0, 0.0, 0.0]
    for i, a in enumerate(points):
        b = points[(i + 1) % len(points)]
        n[0] += (a[1] - b[1]) * (a[2] + b[2])
        n[1] += (a[2] - b[2]) * (a[0] + b[0])
        n[2] += (a[0] - b[0]) * (a[1] + b[1])
    length = math.sqrt(sum(v * v for v in n)) or 1.0
    return [v / length for v in n]


def area(points):
    """The area of a planar polygon."""
    n = [0.0, 0.0, 0.0]
    for i, a in enumerate(points):
        b = points[(i + 1) % len(points)]
        n[0] += a[1] * b[2] - a[2] * b[1]
        n[1] += a[2] * b[0] - a[0] * b[2]
        n[2] += a[0] * b[1] - a[1] * b[0]
    return math.sqrt(sum(v * v for v in n)) / 2


SLIVER = 0.1


def centroid(points):
    return [sum(p[k] for p in points) / len(points) for k in range(3)]


def forward(yaw, pitch):
    y, p = math.radians(yaw), math.radians(pitch)
    return [math.cos(p) * math.cos(y), math.cos(p) * math.sin(y), math.sin(p)]


# ---- page helpers ------------------------------------------------------------------------------

def image(page, expression):
    data = page.evaluate(expression)
    return data["width"], data["height"], base64.b64decode(data["base64"])


def ids_of(pixels):
    """The polygon ids present in an id image (RGBA: id + 1 in RGB)."""
    found = set()
    for i in range(0, len(pixels), 4):
        value = pixels[i] | pixels[i + 1] << 8 | pixels[i + 2] << 16
        if value:
            found.add(value - 1)
    return found


def differing_pixels(a, b):
    """How many RGBA pixels differ between two equal-sized images (rows compared as bytes first)."""
    if len(a) != len(b):
        return max(len(a), len(b)) // 4
    count = 0
    step = 4096
    for start in range(0, len(a), step):
        if a[start:start + step] != b[start:start + step]:
            count += sum(1 for i in range(start, min(len(a), start + step), 4) if a[i:i + 4] != b[i:i + 4])
    return count


def inside_eyes(gbsp, meta, count):
    """Up to `count` eyes in leaves one can stand in: the player start and other entities at eye
    height, then a grid over the level's bounds."""
    candidates = []
    bounds = meta["models"][0].get("bounds")
    lift = min(22, math.dist(bounds[0], bounds[1]) / 100) if bounds else 22  # as the page puts the eyes
    for e in meta["entities"]:
        if e["classname"] == "worldspawn" or "model" in e:
            continue
        o = e["origin"]
        point = [o[0], o[1], o[2] + lift]
        if e["classname"] == "info_player_start":
            candidates.insert(0, point)
        else:
            candidates.append(point)
    if bounds:
        lo, hi = bounds
        for fz in (0.3, 0.5):
            for fy in (0.25, 0.5, 0.75):
                for fx in (0.25, 0.5, 0.75):
                    candidates.append([round(lo[0] + fx * (hi[0] - lo[0]), 3), round(lo[1] + fy * (hi[1] - lo[1]), 3),
                                       round(lo[2] + fz * (hi[2] - lo[2]), 3)])
    if not candidates:
        return []
    answers = queries(gbsp, [f"point {p[0]!r} {p[1]!r} {p[2]!r}" for p in candidates])
    eyes = []
    for point, answer in zip(candidates, answers):
        if answer["contents"] == "empty" and not answer.get("outside") and point not in eyes:
            eyes.append(point)
        if len(eyes) == count:
            break
    return eyes


def cli_draw_order(gbsp, eye):
    out = run(bspinfo, gbsp, "--draw-order", ",".join(repr(float(v)) for v in eye))
    return [int(line.split()[0]) for line in out.splitlines()]


def fragments_json(gbsp, eye):
    out = json.loads(run(bspinfo, gbsp, "--draw-order", ",".join(repr(float(v)) for v in eye), "--json"))
    return {p["fragment"]: p for p in out["polygons"]}


# ---- the checks ------------------------------------------------------------------------------

def check_load(name, page):
    page.collect()
    for error in page.errors:
        fail(f"{name}: {error}")
    page.errors.clear()
    own = [url for url in page.requests if not url.startswith("data:")]
    if len(own) != 1 or not own[0].startswith("file://"):
        fail(f"{name}: the page asked for {own} (only itself expected)")


def check_screenshot(name, page, folder):
    # Without the text over the view (its letters would count as colours).
    page.evaluate("document.getElementById('hud').hidden = true")
    png = page.screenshot()
    page.evaluate("document.getElementById('hud').hidden = false")
    with open(os.path.join(folder, name + ".png"), "wb") as out:
        out.write(png)
    width, height, channels, rows = chromium.decode_png(png)
    box = page.evaluate("(() => { const r = document.getElementById('view').getBoundingClientRect(); "
                        "return [Math.round(r.left), Math.round(r.top), Math.round(r.width), Math.round(r.height)]; })()")
    left, top, w, h = box
    colours, background = set(), 0
    for y in range(top, min(height, top + h)):
        row = rows[y]
        for x in range(left, min(width, left + w)):
            pixel = tuple(row[x * channels:x * channels + 3])
            colours.add(pixel)
            background += pixel == BACKGROUND
    share = 1 - background / max(1, w * h)
    if len(colours) < 2 or share < 0.1:
        fail(f"{name}: the screenshot is nearly blank ({len(colours)} colours, {share:.0%} of the view drawn)")
    return len(colours), share


def camera_axes(yaw, pitch):
    f = forward(yaw, pitch)
    rl = math.hypot(f[1], f[0])
    r = [f[1] / rl, -f[0] / rl, 0.0]
    u = [r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]]
    return f, r, u


TAN_HALF_FOV = math.tan(math.radians(35))  # viewer.js: 70 degrees of vertical field of view


def pixel_ray(eye, yaw, pitch, width, height, x, y):
    """The direction of the ray through the centre of pixel (x, y) of a view (y from the bottom, as
    the id images are read), as viewer.js projects."""
    f, r, u = camera_axes(yaw, pitch)
    ndc_x, ndc_y = 2 * (x + 0.5) / width - 1, 2 * (y + 0.5) / height - 1
    return [f[k] + ndc_x * TAN_HALF_FOV * (width / height) * r[k] + ndc_y * TAN_HALF_FOV * u[k] for k in range(3)]


def window_outline(eye, yaw, pitch, width, height, polygon):
    """The polygon in window coordinates (pixels, y from the bottom), clipped to the near plane."""
    f, r, u = camera_axes(yaw, pitch)
    points = []
    for p in polygon:
        e = [p[k] - eye[k] for k in range(3)]
        points.append((sum(e[k] * r[k] for k in range(3)), sum(e[k] * u[k] for k in range(3)),
                       sum(e[k] * f[k] for k in range(3))))
    clipped = []
    for i, a in enumerate(points):
        b = points[(i + 1) % len(points)]
        if a[2] >= 1:
            clipped.append(a)
        if (a[2] >= 1) != (b[2] >= 1):
            t = (1 - a[2]) / (b[2] - a[2])
            clipped.append(tuple(a[k] + t * (b[k] - a[k]) for k in range(3)))
    aspect = width / height
    return [((x / z / (TAN_HALF_FOV * aspect) + 1) / 2 * width, (y / z / TAN_HALF_FOV + 1) / 2 * height)
            for x, y, z in clipped]


def edge_distance(px, py, outline):
    """The distance in pixels from (px, py) to the nearest edge of an outline."""
    best = math.inf
    for i, (ax, ay) in enumerate(outline):
        bx, by = outline[(i + 1) % len(outline)]
        dx, dy = bx - ax, by - ay
        length = dx * dx + dy * dy
        t = 0 if length == 0 else max(0, min(1, ((px - ax) * dx + (py - ay) * dy) / length))
        best = min(best, math.hypot(px - ax - t * dx, py - ay - t * dy))
    return best


# A pixel whose centre lies on a polygon's edge (within the rasterizer's rounding of its corners
# to a fraction of a pixel) may or may not be covered by it: where that polygon meets another (a
# wall standing on a floor, a pool's side on the ground under it), the depth test can keep one
# and the painter's order the other, and neither is wrong. Such a pixel is a tie: its centre lies
# within TIE pixels of an edge of one of the two polygons. A disagreement anywhere else (inside
# both polygons) is a fault of the order.
TIE = 0.05


def compare_views(name, eye, yaw, pitch, w, h, painter, depth, fragments, what):
    """Fails for every pixel where the two id images differ and it is not a tie; returns the
    number of ties."""
    ties, wrong = 0, []
    step = 4096
    for start in range(0, len(painter), step):
        if painter[start:start + step] == depth[start:start + step]:
            continue
        for i in range(start, min(len(painter), start + step), 4):
            if painter[i:i + 4] == depth[i:i + 4]:
                continue
            a = (painter[i] | painter[i + 1] << 8 | painter[i + 2] << 16) - 1
            b = (depth[i] | depth[i + 1] << 8 | depth[i + 2] << 16) - 1
            x, y = (i // 4) % w, (i // 4) // w
            gap = math.inf
            if a in fragments and b in fragments:
                gap = min(edge_distance(x + 0.5, y + 0.5, window_outline(eye, yaw, pitch, w, h, fragments[f]["vertices"]))
                          for f in (a, b))
                if os.environ.get("GBSP_VIEWER_TIES"):
                    note(f"tie candidate at ({x}, {y}): fragments {a} {b}, {gap:.3g} pixels from an edge")
                if gap <= TIE:
                    ties += 1
                    continue
            wrong.append((x, y, a, b, gap))
    if wrong:
        x, y, a, b, gap = wrong[0]
        fail(f"{name}: eye {eye} yaw {yaw}, {what}: the painter's view and the depth-buffer view differ in "
             f"{len(wrong)} of {w * h} pixels (first at ({x}, {y}): painter fragment {a}, depth buffer fragment {b}, "
             f"{gap:.3g} pixels from the nearer one's edge)")
    return ties


def check_draw_order(name, page, gbsp, eye, yaws, pitch, steps):
    """The page's order against bspinfo's, and its two views against each other."""
    covered_total, ties_total = 0, 0
    page.evaluate(f"gbspViewer.setCamera({json.dumps(eye)}, {yaws[0]}, {pitch})")
    page_order = page.evaluate("gbspViewer.drawOrder()")
    cli_order = cli_draw_order(gbsp, eye)
    if page_order != cli_order:
        first = next((i for i, (a, b) in enumerate(zip(page_order, cli_order)) if a != b), min(len(page_order), len(cli_order)))
        fail(f"{name}: eye {eye}: the page's draw order differs from bspinfo --draw-order at position {first} "
             f"(page {len(page_order)} polygons, bspinfo {len(cli_order)})")
    fragments = fragments_json(gbsp, eye)
    n = len(cli_order)
    for index, yaw in enumerate(yaws):
        page.evaluate(f"gbspViewer.setCamera({json.dumps(eye)}, {yaw}, {pitch})")
        for fraction in (steps if index == 0 else (1.0,)):
            k = round(n * fraction)
            page.evaluate(f"gbspViewer.setOrder(true, {k})")
            w, h, painter = image(page, "gbspViewer.readIds('painter')")
            _, _, depth = image(page, "gbspViewer.readIds('depth')")
            covered_total += sum(1 for i in range(0, len(depth), 4) if depth[i] or depth[i + 1] or depth[i + 2])
            ties_total += compare_views(name, eye, yaw, pitch, w, h, painter, depth, fragments, f"{k} of {n} polygons")
        # The canvas as shown: its two halves, painted and depth-tested, at the last step, the
        # same pixels but at the ties of the id images.
        width, height, canvas = image(page, "gbspViewer.readCanvas()")
        half = width // 2
        tied = {(i // 4) for i in range(0, len(painter), 4) if painter[i:i + 4] != depth[i:i + 4]}
        differ = 0
        for y in range(height):
            row = canvas[y * width * 4:(y + 1) * width * 4]
            left, right = row[:half * 4], row[(width - half) * 4:]
            if left != right:
                differ += sum(1 for x in range(half) if left[x * 4:x * 4 + 4] != right[x * 4:x * 4 + 4]
                              and (y * half + x) not in tied)
        if differ:
            fail(f"{name}: eye {eye} yaw {yaw}: the canvas halves (painter's order, depth buffer) differ in {differ} "
                 "pixels where their polygon ids agree")
    page.evaluate("gbspViewer.setOrder(false)")
    return n, covered_total, ties_total


def check_pvs(name, page, gbsp, eye):
    page.evaluate(f"gbspViewer.setCamera({json.dumps(eye)}, 0, 0)")
    state = page.evaluate("gbspViewer.state()")
    point, pvs = queries(gbsp, [f"point {eye[0]!r} {eye[1]!r} {eye[2]!r}", f"pvs {eye[0]!r} {eye[1]!r} {eye[2]!r}"])
    if state["leaf"] != point["leaf"]:
        fail(f"{name}: eye {eye}: the page puts the camera in leaf {state['leaf']}, bspinfo --query point in "
             f"{point['leaf']}")
    leaves = page.evaluate("gbspViewer.pvsLeaves()")
    if (leaves or []) != pvs["leaves"]:
        fail(f"{name}: eye {eye}: the page's visible leaves ({len(leaves or [])}) are not bspinfo's pvs "
             f"({pvs['count']})")
    visible = set(pvs["leaves"])
    fragments = fragments_json(gbsp, eye)
    # Each fragment's front point: its centroid a little along the way it faces (1e-3 units: far
    # above the tree's tolerance, and below the thinnest leaves the levels have in front of a
    # face; 0.05 steps through a 0.03-unit leaf on retrojam1 into the room behind it). A sliver
    # (area / perimeter below SLIVER units: thinner than the tree's epsilon around it) has no
    # well-defined leaf in front of it and is left out.
    ordered, fronts = [], []
    for f in sorted(fragments):
        points = fragments[f]["vertices"]
        c, n = centroid(points), newell(points)
        perimeter = sum(math.dist(points[i], points[(i + 1) % len(points)]) for i in range(len(points)))
        if area(points) / perimeter < SLIVER:
            continue
        ordered.append(f)
        fronts.append([c[k] + 1e-3 * n[k] for k in range(3)])
    front_leaves = [a["leaf"] for a in queries(gbsp, [f"point {p[0]!r} {p[1]!r} {p[2]!r}" for p in fronts])]
    page.evaluate("gbspViewer.set('pvs', 'off')")
    _, _, ids_off = image(page, "gbspViewer.readIds('scene')")
    page.evaluate("gbspViewer.set('pvs', 'hide')")
    states = page.evaluate("gbspViewer.polygonStates()")
    shown = page.evaluate("gbspViewer.state().pvs_shown")
    culled = {f for f, s in enumerate(states) if s == 0}
    if shown != len(states) - len(culled):
        fail(f"{name}: eye {eye}: the page counts {shown} polygons drawn, its states say {len(states) - len(culled)}")
    wrong_culled = [f for f, leaf in zip(ordered, front_leaves) if f in culled and leaf in visible]
    if wrong_culled:
        fail(f"{name}: eye {eye}: {len(wrong_culled)} fragments hidden by the PVS face a leaf bspinfo says is visible "
             f"(fragment {wrong_culled[0]})")
    # Exactly the fragments none of whose faced leaves (the page's tables) bspinfo's PVS holds.
    faced = page.evaluate(f"Array.from({{length: {len(states)}}}, (_, f) => gbspViewer.describe(f).faced_leaves)")
    expected = {f for f, leaves in enumerate(faced) if not any(leaf in visible for leaf in leaves)}
    if culled != expected:
        fail(f"{name}: eye {eye}: the PVS hides {len(culled)} fragments, {len(expected)} face no visible leaf "
             f"({len(culled - expected)} hidden wrongly, {len(expected - culled)} drawn wrongly)")
    _, _, ids_hide = image(page, "gbspViewer.readIds('scene')")
    drawn_culled = ids_of(ids_hide) & culled
    if drawn_culled:
        fail(f"{name}: eye {eye}: {len(drawn_culled)} fragments hidden by the PVS are still drawn")
    page.evaluate("gbspViewer.set('pvs', 'dim')")
    _, _, ids_dim = image(page, "gbspViewer.readIds('scene')")
    if ids_dim != ids_off:
        fail(f"{name}: eye {eye}: dimming what the PVS hides changed which polygon is where")
    # What the eye's PVS hides is behind walls from there: seen from above the level with the PVS
    # kept (locked) at the eye, the hidden fragments are in the picture with the option off and
    # absent with it on.
    page.evaluate("gbspViewer.set('pvsLock', true)")
    bounds = page.evaluate("gbspViewer.meta.models[0].bounds")
    centre = [(bounds[0][k] + bounds[1][k]) / 2 for k in range(3)]
    size = math.dist(bounds[0], bounds[1])
    above = [centre[0] - 0.45 * size, centre[1] - 0.45 * size, centre[2] + 0.4 * size]
    page.evaluate(f"gbspViewer.setCamera({json.dumps(above)}, 45, -32)")
    if page.evaluate("gbspViewer.state().pvs_leaf") != point["leaf"]:
        fail(f"{name}: eye {eye}: the locked PVS did not stay at the eye's leaf")
    page.evaluate("gbspViewer.set('pvs', 'hide')")
    _, _, above_hide = image(page, "gbspViewer.readIds('scene')")
    page.evaluate("gbspViewer.set('pvs', 'off')")
    _, _, above_off = image(page, "gbspViewer.readIds('scene')")
    seen_culled = ids_of(above_off) & culled
    if ids_of(above_hide) & culled:
        fail(f"{name}: eye {eye}: seen from above, {len(ids_of(above_hide) & culled)} fragments the locked PVS hides "
             "are drawn")
    if len(culled) >= 20 and not seen_culled:
        fail(f"{name}: eye {eye}: none of the {len(culled)} fragments the PVS hides is in the view from above")
    page.evaluate("gbspViewer.set('pvsLock', false)")
    return pvs["count"], len(culled), len(seen_culled)


def check_leak(name, page, pts):
    points = [[float(v) for v in line.split()] for line in open(pts) if line.strip()]
    state = page.evaluate("gbspViewer.state()")
    if state["leak_points"] != len(points):
        fail(f"{name}: the page has {state['leak_points']} leak points, {os.path.basename(pts)} {len(points)}")
    camera = state["camera"]["position"]
    lift = camera[2] - points[0][2]
    if camera[:2] != points[0][:2] or not 0 < lift <= 16:
        fail(f"{name}: the camera starts at {camera}, not just above the leak's start {points[0]}")

    def red_pixels():
        _, _, canvas = image(page, "gbspViewer.readCanvas()")
        return sum(1 for i in range(0, len(canvas), 4) if canvas[i] == 255 and canvas[i + 1] == 0 and canvas[i + 2] == 0)

    page.evaluate("gbspViewer.set('leak', true)")
    with_line = red_pixels()
    page.evaluate("gbspViewer.set('leak', false)")
    without = red_pixels()
    page.evaluate("gbspViewer.set('leak', true)")
    if with_line < 10 or without:
        fail(f"{name}: the leak line: {with_line} red pixels drawn, {without} with it toggled off")
    return len(points), with_line


def check_click(name, page, gbsp, eye, yaw, pitch):
    page.evaluate(f"gbspViewer.setCamera({json.dumps(eye)}, {yaw}, {pitch})")
    left, top, w, h = page.evaluate("(() => { const r = document.getElementById('view').getBoundingClientRect(); "
                                    "return [r.left, r.top, r.width, r.height]; })()")
    x, y = int(w * 0.35), int(h * 0.3)  # off the centre, so a view read upside down picks another face
    width, height, ids = image(page, "gbspViewer.readIds('scene')")
    i = ((height - 1 - y) * width + x) * 4
    under = (ids[i] | ids[i + 1] << 8 | ids[i + 2] << 16) - 1
    page.click(left + x + 0.5, top + y + 0.5)
    text = page.evaluate("document.getElementById('selection').innerText")
    info = page.evaluate(f"gbspViewer.describe({under})") if under >= 0 else None
    if info is None:
        if "Nothing there" not in text:
            fail(f"{name}: a click on an empty pixel selected: {text!r}")
        return None
    expected_line = f"fragment {info['fragment']}" if not info["hidden"] else f"hidden fragment {info['fragment']}"
    for needed in (expected_line, f"{info['brush']} {info['brush_name']}", f"source polygon\t{info['source_polygon']}"):
        if needed not in text:
            fail(f"{name}: the click's selection panel lacks {needed!r}: {text!r}")
    if info["model"] == 0 and not info["hidden"]:
        fragment = fragments_json(gbsp, eye).get(info["fragment"])
        if not fragment:
            fail(f"{name}: the clicked fragment {info['fragment']} is not in bspinfo's draw order")
            return info
        if fragment["brush_name"] != info["brush_name"] or fragment["source_polygon"] != info["source_polygon"]:
            fail(f"{name}: the click names brush {info['brush_name']} polygon {info['source_polygon']}, bspinfo "
                 f"{fragment['brush_name']} polygon {fragment['source_polygon']}")
        if info["contents"] in ("solid", "detail", "detail_wall", "sky"):
            d = pixel_ray(eye, yaw, pitch, width, height, x, height - 1 - y)
            end = [eye[k] + 16384 * d[k] for k in range(3)]
            trace = queries(gbsp, ["trace " + " ".join(repr(v) for v in eye + end)])[0]
            points = fragment["vertices"]
            n, c = newell(points), centroid(points)
            distance = abs(sum(n[k] * (trace["end"][k] - c[k]) for k in range(3)))
            if not trace["hit"] or distance > 1.0:
                fail(f"{name}: a trace along the clicked pixel's ray ends {distance:.3f} units off the clicked "
                     f"fragment {info['fragment']}'s plane (hit {trace['hit']})")
    return info


def check_idle(name, page):
    """Nothing runs on its own; a held key runs frames, which stop when it is released."""
    before = page.evaluate("({...window.__gbspCalls})")
    time.sleep(1.0)
    after = page.evaluate("({...window.__gbspCalls})")
    if before != after:
        fail(f"{name}: the page worked while left alone: {before} then {after}")
    for key in ("timeout", "interval", "fetch", "xhr", "websocket", "eventsource", "beacon", "worker"):
        if after[key]:
            fail(f"{name}: the page called {key} {after[key]} times")
    start = page.evaluate("gbspViewer.state().camera.position")
    page.send("Input.dispatchKeyEvent", {"type": "keyDown", "code": "KeyW", "key": "w", "windowsVirtualKeyCode": 87})
    time.sleep(0.4)
    page.send("Input.dispatchKeyEvent", {"type": "keyUp", "code": "KeyW", "key": "w", "windowsVirtualKeyCode": 87})
    moved = page.evaluate("gbspViewer.state().camera.position")
    time.sleep(0.3)
    settled = page.evaluate("({...window.__gbspCalls})")
    time.sleep(0.7)
    final = page.evaluate("({...window.__gbspCalls})")
    if moved == start or settled["raf"] <= after["raf"]:
        fail(f"{name}: holding W did not move the camera ({start} -> {moved}, {settled['raf'] - after['raf']} frames)")
    if final != settled:
        fail(f"{name}: frames went on after the key was released: {settled} then {final}")
    return settled["raf"] - after["raf"]


# ---- main ------------------------------------------------------------------------------------

def main():
    binary = chromium.find_chromium()
    if not binary:
        print("viewer_test: no Chromium (scripts/setup.sh installs Debian's chromium); skipped")
        sys.exit(77)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    started = time.monotonic()
    with chromium.Browser(binary) as browser:
        for name, path, options, tier in LEVELS:
            thorough = tier == 2
            level_started = time.monotonic()
            CLOCK[0] = level_started
            report = []
            if path is None:
                path = knights_open(work)
            gbsp = os.path.join(work, name + ".gbsp")
            # The page shows any PVS; the quick one spares minutes of flow on the shared levels.
            result = subprocess.run([bspc, path, "-o", gbsp, "-q", "--vis", "fast", *options], capture_output=True,
                                    text=True)
            if result.returncode != 0:
                fail(f"{name}: bspc exit {result.returncode}: {result.stderr[-500:]}")
                continue
            html = os.path.join(work, name + ".html")
            run(bspinfo, gbsp, "--html", html, "-q")
            lap("compile", report)
            page = browser.open("file://" + html, WIDTH, HEIGHT, before_load=INSTRUMENT)
            try:
                page.evaluate("gbspViewerReady.then(() => true)")
                lap("open", report)
                check_load(name, page)
                meta = page.evaluate("gbspViewer.meta")
                load_ms = page.evaluate("gbspViewer.loadMilliseconds")
                colours, share = check_screenshot(name, page, work)
                report.append(f"{os.path.getsize(html)} bytes, loaded in {load_ms:.0f} ms, {colours} colours over "
                          f"{share:.0%} of the view")
                lap("screenshot", report)
                pts = os.path.splitext(gbsp)[0] + ".pts"
                if os.path.exists(pts):
                    points, red = check_leak(name, page, pts)
                    report.append(f"leak: {points} points, {red} red pixels")
                    lap("leak", report)
                eyes = inside_eyes(gbsp, meta, 2 if thorough else 1) if tier else []
                if tier and not eyes:
                    fail(f"{name}: no eye inside the level found")
                if thorough:
                    views = [(eye, (0, 120, 240) if k == 0 else (60,), (0.5, 1.0) if k == 0 else (1.0,))
                             for k, eye in enumerate(eyes)]
                else:
                    views = [(eye, (0, 180), (1.0,)) for eye in eyes]
                for eye, yaws, steps in views:
                    n, covered, ties = check_draw_order(name, page, gbsp, eye, yaws, -10, steps)
                    report.append(f"eye {[round(v, 2) for v in eye]}: draw order of {n} agrees, {covered} pixels "
                                  f"compared, {ties} ties")
                    if covered == 0:
                        fail(f"{name}: eye {eye}: nothing drawn in any view; the comparison says nothing")
                    lap("draw order", report)
                if thorough and meta.get("pvs") and eyes:
                    for eye in eyes[:1] if which == "bundled" else eyes:
                        seen, culled, in_view = check_pvs(name, page, gbsp, eye)
                        report.append(f"pvs at {eye}: {seen} leaves visible, {culled} fragments hidden "
                                      f"({in_view} of them in the view from above)")
                        lap("pvs", report)
                if thorough and eyes:
                    info = check_click(name, page, gbsp, eyes[0], 30, -20)
                    report.append(f"click: {info and (info['fragment'], info['brush_name'])}")
                    lap("click", report)
                if name in IDLE_CHECKED:
                    frames = check_idle(name, page)
                    report.append(f"idle: no work; {frames} frames while W was held")
                check_load(name, page)
            except (chromium.ProtocolError, TimeoutError, RuntimeError) as error:
                fail(f"{name}: {error}")
            finally:
                page.close()
            note(f"{name}: {'; '.join(report)} ({time.monotonic() - level_started:.1f} s)")
    note(f"{len(LEVELS)} levels, {failures} failure(s), {time.monotonic() - started:.1f} s")
    sys.exit(1 if failures else 0)


main()
