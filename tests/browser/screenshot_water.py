#!/usr/bin/env python3
"""Writes docs/images/viewer-inside-water.png: the viewer page of tests/maps/liquid_csg.map seen
from inside its first water brush (x -128..0, y -64..64, z 0..64), looking up through the water's
surface: the surface, drawn from both sides (kDrawnBothSides), is seen from below, while the
room's walls are culled from behind as before. Headless Chromium at 960 x 540.

usage: tests/browser/screenshot_water.py BUILD_DIR OUT.png"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import chromium  # noqa: E402

build, out = sys.argv[1:3]
source = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
chromium.viewer_screenshot(build, os.path.join(source, "tests", "maps", "liquid_csg.map"), out, 960, 540,
                           ["gbspViewer.setCamera([-110, -40, 24], 30, 25)"])
