#!/usr/bin/env python3
"""Writes the README's picture of the viewer page (docs/images/viewer-retrojam1.png): the shared
level retrojam1_ericw, its draw order from a corridor painted to 96 % beside the depth buffer,
in headless Chromium at 1280 x 720.

usage: tests/browser/screenshot.py BUILD_DIR LEVELS_DIR OUT.png"""
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import chromium  # noqa: E402

build, levels, out = sys.argv[1:4]
with tempfile.TemporaryDirectory() as work:
    gbsp, html = os.path.join(work, "retrojam1_ericw.gbsp"), os.path.join(work, "retrojam1_ericw.html")
    subprocess.run([os.path.join(build, "tools", "bspc"), os.path.join(levels, "retrojam1_ericw.map"), "-o", gbsp, "-q"],
                   check=True)
    subprocess.run([os.path.join(build, "tools", "bspinfo"), gbsp, "--html", html, "-q"], check=True)
    with chromium.Browser() as browser:
        page = browser.open("file://" + html, 1280, 720)
        page.evaluate("gbspViewerReady.then(() => true)")
        page.evaluate("gbspViewer.setCamera([608, -768, 830], 0, -5)")
        page.evaluate("gbspViewer.setOrder(true, Math.round(gbspViewer.drawOrder().length * 0.96))")
        png = page.screenshot()
        page.collect()
        if page.errors:
            sys.exit("screenshot: " + "; ".join(page.errors))
with open(out, "wb") as f:
    f.write(png)
print(f"screenshot: wrote {out} ({len(png)} bytes)")
