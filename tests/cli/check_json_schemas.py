#!/usr/bin/env python3
"""Every JSON document the tools print validates against its published schema (docs/schemas/),
and all of them speak one dialect: a schema_version member, snake_case keys.

  bspinfo FILE --json                        docs/schemas/statistics.schema.json
  bspinfo FILE --draw-order X,Y,Z --json     docs/schemas/draw-order.schema.json
  bspinfo FILE --verify --json               docs/schemas/verify.schema.json (a sound file and one
                                             with a planted wrong-side violation)
  bspinfo FILE --entities                    docs/schemas/entity-manifest.schema.json
  bspc --stats-json FILE                     docs/schemas/stats.schema.json, once bspc writes a
                                             schema_version (until then: reported, not failed)

The maps: the bundled ones (hall, seed_example, knights, the glTF hall, and door.map, whose
brush entities are submodels) and, when present, the Quake levels. Exits 77 (skipped) without the python3-jsonschema package.

usage: check_json_schemas.py BSPC BSPINFO SOURCE_DIR WORK_DIR [QUAKE_MAPS_DIR]"""
import glob
import json
import os
import re
import struct
import subprocess
import sys
import zlib

try:
    import jsonschema
except ImportError:
    print("check_json_schemas: python3-jsonschema is not installed; skipped")
    sys.exit(77)

bspc, bspinfo, source, work = sys.argv[1:5]
quake = sys.argv[5] if len(sys.argv) > 5 else ""
os.makedirs(work, exist_ok=True)
failures = 0
checked = 0


def fail(message):
    global failures
    failures += 1
    print(f"check_json_schemas: FAIL: {message}")


def validator(name):
    with open(f"{source}/docs/schemas/{name}.schema.json") as f:
        schema = json.load(f)
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


schemas = {name: validator(name) for name in ["statistics", "draw-order", "verify", "entity-manifest", "stats"]}
snake = re.compile(r"^[a-z][a-z0-9]*(_[a-z0-9]+)*$")


def keys_are_snake_case(value, path, what):
    """Every member name is snake_case, except free-form entity key/values and $schema."""
    if isinstance(value, dict):
        for key, member in value.items():
            if key != "$schema" and not snake.match(key):
                fail(f"{what}: {path}/{key}: the member name is not snake_case")
            if key != "keys":
                keys_are_snake_case(member, f"{path}/{key}", what)
    elif isinstance(value, list):
        for i, item in enumerate(value):
            keys_are_snake_case(item, f"{path}/{i}", what)


def check_document(text, schema, what):
    global checked
    checked += 1
    try:
        document = json.loads(text)
    except json.JSONDecodeError as error:
        fail(f"{what}: not JSON: {error}")
        return None
    for error in list(schemas[schema].iter_errors(document))[:3]:
        fail(f"{what}: /{'/'.join(map(str, error.path))}: {error.message}")
    if not isinstance(document, dict) or "schema_version" not in document:
        fail(f"{what}: no schema_version member")
    keys_are_snake_case(document, "", what)
    return document


def run(args, expect=(0,)):
    result = subprocess.run(args, capture_output=True, text=True)
    if result.returncode not in expect:
        fail(f"{' '.join(args)}: exit {result.returncode}: {result.stderr.strip()}")
    return result.stdout


maps = [f"{source}/maps/hall.obj", f"{source}/maps/seed_example.obj", f"{source}/maps/knights/knights.obj",
        f"{source}/maps/gltf/hall.glb", f"{source}/maps/door.map"]
if quake:
    maps += [path for path in [f"{quake}/qbspfeatures.obj", f"{quake}/q1_mountain.obj"] if os.path.exists(path)]

stats_note = ""
for path in maps:
    name = os.path.basename(path).replace(".", "_")
    gbsp = f"{work}/{name}.gbsp"
    stats_file = f"{work}/{name}.stats.json"
    run([bspc, path, "-o", gbsp, "-q", "--verify", "--stats-json", stats_file])
    check_document(run([bspinfo, gbsp, "--json"]), "statistics", f"{name}: bspinfo --json")
    check_document(run([bspinfo, gbsp, "--draw-order", "0,0,64", "--json"]), "draw-order",
                   f"{name}: bspinfo --draw-order --json")
    check_document(run([bspinfo, gbsp, "--draw-order", "0,0,64", "--front-to-back", "--json"]), "draw-order",
                   f"{name}: bspinfo --draw-order --front-to-back --json")
    check_document(run([bspinfo, gbsp, "--verify", "--json"]), "verify", f"{name}: bspinfo --verify --json")
    check_document(run([bspinfo, gbsp, "--entities"]), "entity-manifest", f"{name}: bspinfo --entities")
    with open(stats_file) as f:
        stats_text = f.read()
    if "schema_version" in json.loads(stats_text):
        check_document(stats_text, "stats", f"{name}: bspc --stats-json")
    else:
        stats_note = "bspc --stats-json has no schema_version yet: not checked against docs/schemas/stats.schema.json"

# A planted violation: the root node's plane turned around (normal and distance negated,
# the directory's CRC-32 recomputed), so the oracle reports wrong-side violations with every
# member.
with open(f"{work}/hall_obj.gbsp", "rb") as f:
    data = bytearray(f.read())
magic, version, lump_count, _ = struct.unpack_from("<4sIII", data, 0)
nodes_at = planes_at = None
for entry in range(lump_count):
    at = 16 + 32 * entry
    lump_type, element_size, offset, size, _ = struct.unpack_from("<IIQQI", data, at)
    if lump_type == 2:
        planes_at = (at, offset, size)
    if lump_type == 3:
        nodes_at = offset
root_plane = struct.unpack_from("<I", data, nodes_at)[0]
at, offset, size = planes_at
record = offset + 32 * root_plane
values = struct.unpack_from("<dddd", data, record)
struct.pack_into("<dddd", data, record, *[-v for v in values])
struct.pack_into("<I", data, at + 24, zlib.crc32(bytes(data[offset:offset + size])) & 0xFFFFFFFF)
with open(f"{work}/swapped.gbsp", "wb") as f:
    f.write(data)
report = check_document(run([bspinfo, f"{work}/swapped.gbsp", "--verify", "--json"], expect=(4,)), "verify",
                        "swapped.gbsp: bspinfo --verify --json")
if report is not None:
    if report.get("ok") is not False or not report.get("violations"):
        fail("swapped.gbsp: the planted violation was not reported")
    elif not any("brush" in v and "brush_name" in v for v in report["violations"]):
        fail("swapped.gbsp: no violation names its brush by index and name")

if stats_note:
    print(f"check_json_schemas: note: {stats_note}")
print(f"check_json_schemas: {checked} documents checked, {failures} failure(s)")
sys.exit(1 if failures else 0)
