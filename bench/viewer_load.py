#!/usr/bin/env python3
"""How big the viewer page (bspinfo --html) is and how long headless Chromium takes to show it.

For each level: compile it, write its page, then open the page RUNS times in a fresh tab of one
headless Chromium (SwiftShader WebGL, as the tests run it) and read the page's own clock:
gbspViewer.loadMilliseconds is performance.now() once the first frame is drawn and read back,
counted from the start of the navigation (reading the file, parsing the page, inflating the
tables, building the buffers, compiling the shaders, the first frame). Prints a Markdown table
of the page's size and the median, fastest and slowest load (docs/benchmarks.md), and the
machine's load average, which these figures depend on.

usage: bench/viewer_load.py BUILD_DIR WORK_DIR [LEVELS_DIR] [--runs N]
  levels: a mapgen level of about 1,200 brushes, and the shared Quake levels when LEVELS_DIR is
  given (their .map files)."""
import os
import statistics
import subprocess
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "tests", "browser"))
import chromium  # noqa: E402

args = [a for a in sys.argv[1:] if not a.startswith("--")]
runs = 5
if "--runs" in sys.argv:
    runs = int(sys.argv[sys.argv.index("--runs") + 1])
    args = [a for a in args if a != str(runs)]
build, work = args[0], args[1]
levels_dir = args[2] if len(args) > 2 else ""
bspc = os.path.join(build, "tools", "bspc")
bspinfo = os.path.join(build, "tools", "bspinfo")
mapgen = os.path.join(build, "tools", "mapgen", "mapgen")
os.makedirs(work, exist_ok=True)

levels = []
generated = os.path.join(work, "mapgen_1200.obj")
subprocess.run([mapgen, "-o", generated, "--polygons", "7800", "--seed", "1", "-q"], check=True)
levels.append(("mapgen --polygons 7800 (1,200 brushes)", generated))
if levels_dir:
    for name in ("qbspfeatures", "q1_mountain", "retrojam1_ericw"):
        levels.append((name + ".map", os.path.join(levels_dir, name + ".map")))

rows = []
with chromium.Browser() as browser:
    for label, source in levels:
        base = os.path.join(work, os.path.splitext(os.path.basename(source))[0])
        subprocess.run([bspc, source, "-o", base + ".gbsp", "-q"], check=True)
        subprocess.run([bspinfo, base + ".gbsp", "--html", base + ".html", "-q"], check=True)
        times = []
        for _ in range(runs):
            page = browser.open("file://" + base + ".html", 1280, 720)
            page.evaluate("gbspViewerReady.then(() => true)")
            times.append(page.evaluate("gbspViewer.loadMilliseconds"))
            state = page.evaluate("gbspViewer.state()")
            brushes = len(page.evaluate("gbspViewer.meta.brush_names"))
            page.close()
        rows.append((label, brushes, state["world_drawn"], state["polygons"], os.path.getsize(base + ".html"), times))

print(f"Chromium {subprocess.run([browser.binary, '--version'], capture_output=True, text=True).stdout.strip()}, "
      f"load average {os.getloadavg()[0]:.1f} at the end, {runs} runs each")
print()
print("| level | brushes | polygons drawn (all) | page | load, median | fastest | slowest |")
print("|---|---:|---:|---:|---:|---:|---:|")
for label, brushes, drawn, polygons, size, times in rows:
    print(f"| {label} | {brushes:,} | {drawn:,} ({polygons:,}) | {size / 1e6:.2f} MB | "
          f"{statistics.median(times) / 1000:.2f} s | {min(times) / 1000:.2f} s | {max(times) / 1000:.2f} s |")
