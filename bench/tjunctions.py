#!/usr/bin/env python3
"""What the T-junction repair costs (docs/benchmarks.md, "T-junctions"): each map compiled by
bspc with its default options and with --no-tjunc, RUNS times each (default 3), and one
markdown row per map: the vertices the stage added, the fragments it touched, the vertices it
welded, the positions it left out, the median seconds of the stage and of the build, the
median CPU seconds of the whole compile both ways (the stage's CPU is their difference: a
shared machine stretches wall times, less so CPU times), the output bytes both ways and their
ratio, and the peak memory both ways (largest of the runs).

usage: tjunctions.py BUILD_DIR MAP... (RUNS in the environment; EXTRA_ARGS are passed to bspc)"""
import json
import os
import statistics
import subprocess
import sys
import tempfile


def run(bspc, path, extra, out_dir):
    output = os.path.join(out_dir, "level.gbsp")
    stats = os.path.join(out_dir, "stats.json")
    command = [bspc, path, "-o", output, "-q", "--stats-json", stats] + extra + os.environ.get("EXTRA_ARGS", "").split()
    subprocess.run(command, check=True)
    with open(stats) as f:
        return json.load(f)


def main():
    build, maps = sys.argv[1], sys.argv[2:]
    bspc = os.path.join(build, "tools", "bspc")
    runs = int(os.environ.get("RUNS", "3"))
    print("| map | vertices before | added | fragments touched | welded | left out | stage ms | build ms "
          "| compile CPU s, --no-tjunc | compile CPU s | bytes, --no-tjunc | bytes | growth | peak MiB, --no-tjunc | peak MiB |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as work:
        for path in maps:
            on = [run(bspc, path, [], work) for _ in range(runs)]
            off = [run(bspc, path, ["--no-tjunc"], work) for _ in range(runs)]
            counts, plain = on[0]["counts"], off[0]["counts"]
            stage = statistics.median(r["seconds"]["tjunctions"] for r in on)
            build_s = statistics.median(r["seconds"]["build"] for r in on)
            bytes_on, bytes_off = counts["output_bytes"], plain["output_bytes"]
            cpu_on = statistics.median(r["cpu_seconds"]["compile"] for r in on)
            cpu_off = statistics.median(r["cpu_seconds"]["compile"] for r in off)
            peak_on = max(r["peak_memory_mib"] for r in on)
            peak_off = max(r["peak_memory_mib"] for r in off)
            print(f"| {os.path.basename(path)} | {plain['vertices']:,} | {counts['tjunction_vertices_added']:,} "
                  f"| {counts['tjunction_fragments_touched']:,} | {counts['tjunction_vertices_welded']:,} "
                  f"| {counts['tjunction_candidates_rejected'] + counts['tjunction_welds_refused']:,} "
                  f"| {1e3 * stage:.2f} | {1e3 * build_s:.1f} | {cpu_off:.3f} | {cpu_on:.3f} | {bytes_off:,} | {bytes_on:,} "
                  f"| {100.0 * (bytes_on - bytes_off) / bytes_off:+.1f} % | {peak_off:.0f} | {peak_on:.0f} |")


if __name__ == "__main__":
    main()
