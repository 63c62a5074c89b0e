#!/usr/bin/env python3
"""Checks docs/schemas/entity-manifest.schema.json: it is a valid 2020-12 schema, and the demo
manifest, the canonical dump of the compiled demo map and the Quake levels' entity lists
conform to it. Exits 77 (skipped) without the python3-jsonschema package.

usage: check_schema.py SOURCE_DIR CANONICAL_DUMP [QUAKE_MAPS_DIR]"""
import glob
import json
import sys

try:
    import jsonschema
except ImportError:
    print("check_schema: python3-jsonschema is not installed; skipped")
    sys.exit(77)

source, dump = sys.argv[1], sys.argv[2]
quake = sys.argv[3] if len(sys.argv) > 3 else ""
with open(f"{source}/docs/schemas/entity-manifest.schema.json") as f:
    schema = json.load(f)
jsonschema.Draft202012Validator.check_schema(schema)
validator = jsonschema.Draft202012Validator(schema)
files = [f"{source}/maps/knights/knights.ents.json", dump]
if quake:
    files += sorted(glob.glob(f"{quake}/*.entities.json"))
failed = 0
for path in files:
    with open(path) as f:
        errors = list(validator.iter_errors(json.load(f)))
    for error in errors[:3]:
        print(f"check_schema: {path}: /{'/'.join(map(str, error.path))}: {error.message}")
    failed += bool(errors)
print(f"check_schema: {len(files) - failed} of {len(files)} files conform")
sys.exit(1 if failed else 0)
