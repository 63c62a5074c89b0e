#!/usr/bin/env python3
"""Writes the README's picture of the viewer page (docs/images/viewer-retrojam1.png): the shared
level retrojam1_ericw, its draw order from a corridor painted to 96 % beside the depth buffer,
in headless Chromium at 1280 x 720.

usage: tests/browser/screenshot.py BUILD_DIR LEVELS_DIR OUT.png"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import chromium  # noqa: E402

build, levels, out = sys.argv[1:4]
chromium.viewer_screenshot(build, os.path.join(levels, "retrojam1_ericw.map"), out, 1280, 720, [
    "gbspViewer.setCamera([608, -768, 830], 0, -5)",
    "gbspViewer.setOrder(true, Math.round(gbspViewer.drawOrder().length * 0.96))",
])
