#!/usr/bin/env python3
"""The layering rules (CONTRIBUTING.md, docs/architecture.md), checked on the sources:

- no cycle between folders: a folder never includes (directly or through others) a folder
  that includes it;
- the library (lib/gbsp/X) never includes a reader (formats/) or a tool (tools/): the
  library stands alone, readers and tools are built on it; a reader never includes a tool;
- the layout: the readers sit in formats/ (included as "gbsp/formats/..."), the .gbsp codec
  in lib/gbsp/gbspfile/; no lib/gbsp/formats/ or lib/gbsp/format/ folder comes back, and
  every "gbsp/..." include names a file of lib/gbsp/ or formats/;
- the library and the readers never print, exit, or touch process-wide state: no
  stdout/stderr writes, no exit/abort, no signal handlers, no TBB global_control objects;
- one .gbsp codec: every lump's codec lives in lib/gbsp/gbspfile/ (the container, the
  entity lump, the visibility lumps, the models lump), and nothing outside that folder reads
  or writes lump bytes: no other file includes its little-endian field codec (byte_codec.h),
  uses ByteReader/ByteWriter, or calls a single lump's codec (decodeEntityLump,
  decodeVisibilityLump, encodeEntityLump, encodeVisibilityLump, encodeModelsLump); the tools
  and the rest of the library go through GbspFile (decodeGbsp, encodeGbsp,
  encodeOptionalLumps).

usage: layering.py SOURCE_DIR"""
import os
import re
import sys

source = sys.argv[1]
failures = 0


def fail(message):
    global failures
    failures += 1
    print(f"layering: FAIL: {message}")


# A folder is a library part (lib/gbsp/X: "lib/X"), a reader (formats/X: "formats/X", or
# "formats" for its top-level files such as map_input.h) or a tool (tools/X). The readers are
# part of the installed library but sit above it.
def folder_of(path):
    parts = path.split("/")
    if parts[0] == "formats":
        return "formats/" + parts[1] if len(parts) > 2 else "formats"
    if parts[:2] == ["lib", "gbsp"] and len(parts) > 3:
        return "lib/" + parts[2]
    return "/".join(parts[:2]) if len(parts) > 2 else parts[0]


# Where an include resolves: a reader's header is "gbsp/formats/..." (formats/...), every other
# library header "gbsp/..." (lib/gbsp/...); anything else with a folder is a tool's (tools/x).
# A "gbsp/..." include that names no file: "missing".
def resolve(include):
    parts = include.split("/")
    if parts[:2] == ["gbsp", "formats"]:
        rest = "/".join(parts[2:])
        return folder_of("formats/" + rest) if os.path.isfile(os.path.join(source, "formats", rest)) else "missing"
    if parts[0] == "gbsp" and len(parts) > 1:
        return folder_of("lib/" + include) if os.path.isfile(os.path.join(source, "lib", include)) else "missing"
    if len(parts) > 1 and os.path.isdir(os.path.join(source, "tools", parts[0])):
        return "tools/" + parts[0]
    return None


for old, new in (("lib/gbsp/formats", "formats/"), ("lib/gbsp/format", "lib/gbsp/gbspfile/")):
    if os.path.isdir(os.path.join(source, old)):
        fail(f"{old}/ exists: its files belong in {new}")

CODEC = "lib/gbsp/gbspfile"
for codec in ("entity_lump.h", "visibility_lump.h", "gbsp_format.h", "byte_codec.h"):
    if not os.path.isfile(os.path.join(source, CODEC, codec)):
        fail(f"{CODEC}/{codec} is missing: every lump's codec lives in {CODEC}/")
for stray in ("lib/gbsp/entity/entity_lump.h", "lib/gbsp/entity/entity_lump.cpp", "lib/gbsp/vis/visibility_lump.h"):
    if os.path.exists(os.path.join(source, stray)):
        fail(f"{stray} exists: a lump's codec belongs in {CODEC}/")
LUMP_BYTES = re.compile(r'"gbsp/gbspfile/byte_codec\.h"|\bByte(?:Reader|Writer)\b|'
                        r"\b(?:decodeEntityLump|decodeVisibilityLump|encodeEntityLump|encodeVisibilityLump|"
                        r"encodeModelsLump)\s*\(")

edges = {}
for root in ("lib", "formats", "tools"):
    for directory, _, files in os.walk(os.path.join(source, root)):
        for name in files:
            if not name.endswith((".h", ".cpp")):
                continue
            path = os.path.relpath(os.path.join(directory, name), source)
            here = folder_of(path)
            text = open(os.path.join(source, path), encoding="utf-8").read()
            for include in re.findall(r'#include "([^"]+)"', text):
                there = resolve(include)
                if there == "missing":
                    fail(f"{path} includes {include}, which is no file of lib/ or formats/")
                    continue
                if there and there != here:
                    edges.setdefault(here, set()).add(there)
                    if here.startswith("lib") and not there.startswith("lib"):
                        fail(f"{path} includes {include} ({there}): the library includes no reader or tool")
                    if here.startswith("formats") and there.startswith("tools"):
                        fail(f"{path} includes {include} ({there}): a reader includes no tool")
            if not path.startswith(CODEC + "/"):
                found = LUMP_BYTES.search(re.sub(r"//.*", "", text))
                if found:
                    fail(f"{path} uses {found.group(0).strip()}: only {CODEC}/ reads or writes lump bytes "
                         "(go through GbspFile: decodeGbsp, encodeGbsp, encodeOptionalLumps)")
            if here.startswith(("lib/", "formats")):
                code = re.sub(r"//.*", "", text)
                for pattern, what in ((r"std::cout|std::cerr|\bprintf\s*\(|\bfprintf\s*\(|\bputs\s*\(", "prints"),
                                      (r"\bstd::exit\b|[^_\w]exit\s*\(|\babort\s*\(", "exits"),
                                      (r"\bsigaction\b|\bstd::signal\b|[^_\w]signal\s*\(", "handles signals"),
                                      (r"global_control\s+\w+\s*[({]|global_control\s*[({]", "sets TBB's process-wide limits")):
                    if re.search(pattern, code):
                        fail(f"{path} {what}: the library and the readers never do (the tools do)")


# Cycles between folders.
def find_cycle():
    state = {}

    def visit(node, path):
        state[node] = 1
        for nxt in sorted(edges.get(node, ())):
            if state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            if state.get(nxt) is None:
                found = visit(nxt, path + [nxt])
                if found:
                    return found
        state[node] = 2
        return None

    for node in sorted(edges):
        if state.get(node) is None:
            found = visit(node, [node])
            if found:
                return found
    return None


cycle = find_cycle()
if cycle:
    fail("folders include each other: " + " -> ".join(cycle))
print(f"layering: {len(edges)} folders, {sum(len(v) for v in edges.values())} folder dependencies, {failures} failure(s)")
sys.exit(1 if failures else 0)
