#!/usr/bin/env python3
"""No function of the library (lib/) or the input readers (formats/) is longer than 150 lines
(CONTRIBUTING.md: a stage body is named steps with plain structs between them).

The lengths come from Universal Ctags (`ctags --fields=+ne`: each function's first line and its
`end:` line). ALLOWED names the functions still over the limit that are being split; a name
there that is no longer over the limit fails too, so the list only shrinks.

usage: function_length.py SOURCE_DIR CTAGS"""
import os
import subprocess
import sys

LIMIT = 150
# path:function of the functions allowed over the limit for now (each one a split in progress);
# empty: every function is within the limit.
ALLOWED = set()

source, ctags = sys.argv[1], sys.argv[2]
try:
    result = subprocess.run([ctags, "-R", "--languages=C++", "--c++-kinds=f", "--fields=+ne", "-f", "-", "lib", "formats"],
                            cwd=source, capture_output=True, text=True)
except OSError as error:
    print(f"function_length: FAIL: cannot run ctags ({ctags}: {error}); install universal-ctags (scripts/setup.sh)")
    sys.exit(1)
if result.returncode != 0 or "Universal Ctags" not in subprocess.run([ctags, "--version"], capture_output=True,
                                                                       text=True).stdout:
    print(f"function_length: FAIL: {ctags} is not a working Universal Ctags: {result.stderr.strip()}")
    sys.exit(1)

lengths = {}
for line in result.stdout.splitlines():
    if line.startswith("!"):
        continue
    fields = line.split("\t")
    name, path = fields[0], fields[1]
    extra = dict(f.split(":", 1) for f in fields[3:] if ":" in f)
    if "line" not in extra or "end" not in extra:
        continue
    key = f"{path}:{name}"
    lengths[key] = max(lengths.get(key, 0), int(extra["end"]) - int(extra["line"]) + 1)

failures = 0
for key, length in sorted(lengths.items()):
    if length > LIMIT and key not in ALLOWED:
        failures += 1
        print(f"function_length: FAIL: {key} is {length} lines (at most {LIMIT}): split it into named steps")
for key in sorted(ALLOWED):
    if lengths.get(key, 0) <= LIMIT:
        failures += 1
        print(f"function_length: FAIL: {key} is allowed over {LIMIT} lines but is "
              f"{lengths.get(key, 'not found')}: take it off the list in {os.path.basename(__file__)}")
print(f"function_length: {len(lengths)} functions, {len(ALLOWED)} allowed over {LIMIT} lines, {failures} failure(s)")
sys.exit(1 if failures else 0)
