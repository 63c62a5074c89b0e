#!/usr/bin/env python3
"""Checks and runs the code blocks of a document about the installed library (docs/library.md),
so that what it shows is what the tests build.

Each fenced block is preceded by one of these HTML comments (invisible when rendered):

  <!-- file: PATH -->    the block is the whole text of PATH (relative to the source folder),
                         a file a test builds (tests/pipeline/consumer*/): the two must be equal
  <!-- part of: PATH --> the block's lines are consecutive lines of PATH
  <!-- example -->       a transcript run in WORK_DIR: the commands follow "$ ", and every other
                         line (except "...") must appear in what they print (runs of spaces as
                         one); it must exit 0
  <!-- not run: REASON -->

Before the first example, every file block is written into WORK_DIR (by its file name), so
the examples build exactly the files shown. The examples run with bash -e in WORK_DIR, with
the caller's environment (the test sets GBSP_PREFIX, PATH and CXX).

usage: doc_blocks.py SOURCE_DIR DOC WORK_DIR"""
import os
import re
import subprocess
import sys

source, doc, work = sys.argv[1:4]
failures = 0


def fail(message):
    global failures
    failures += 1
    print(f"doc_blocks: FAIL: {message}")


def squeeze(text):
    return re.sub(r"[ \t]+", " ", text.strip())


def blocks(path):
    """(line number, marker, lines) of each fenced block."""
    text = open(path, encoding="utf-8").read().split("\n")
    found = []
    i = 0
    while i < len(text):
        if not text[i].startswith("```"):
            i += 1
            continue
        start = i
        i += 1
        lines = []
        while i < len(text) and not text[i].startswith("```"):
            lines.append(text[i])
            i += 1
        i += 1
        marker = text[start - 1].strip() if start > 0 else ""
        found.append((start + 1, marker, lines))
    return found


def run_transcript(lines, what):
    commands = [line[2:] for line in lines if line.startswith("$ ")]
    expected = [line for line in lines if not line.startswith("$ ") and line.strip() and line.strip() != "..."]
    if not commands:
        fail(f"{what}: an example without a \"$ \" command")
        return
    result = subprocess.run(["bash", "-e", "-o", "pipefail", "-c", "\n".join(commands)], cwd=work,
                            capture_output=True, text=True, timeout=600)
    output = [squeeze(line) for line in (result.stdout + result.stderr).split("\n")]
    if result.returncode != 0:
        fail(f"{what}: exit {result.returncode}\n--- output:\n" + (result.stdout + result.stderr)[-3000:])
        return
    for line in expected:
        if squeeze(line) not in output:
            fail(f"{what}: the document shows the line\n  {line}\nwhich the commands do not print")


os.makedirs(work, exist_ok=True)
found = blocks(os.path.join(source, doc))
files = examples = 0
for number, marker, lines in found:
    what = f"{doc}:{number}"
    shown = re.match(r"^<!-- file: (\S+) -->$", marker)
    if shown:
        files += 1
        path = os.path.join(source, shown.group(1))
        if not os.path.isfile(path):
            fail(f"{what}: the block names {shown.group(1)}, which does not exist")
            continue
        actual = open(path, encoding="utf-8").read()
        if actual != "\n".join(lines) + "\n":
            fail(f"{what}: the block differs from {shown.group(1)} (the document shows the file whole)")
        with open(os.path.join(work, os.path.basename(path)), "w", encoding="utf-8") as out:
            out.write(actual)
        continue
    part = re.match(r"^<!-- part of: (\S+) -->$", marker)
    if part:
        files += 1
        path = os.path.join(source, part.group(1))
        if not os.path.isfile(path):
            fail(f"{what}: the block names {part.group(1)}, which does not exist")
            continue
        actual = open(path, encoding="utf-8").read()
        if "\n" + "\n".join(lines) + "\n" not in "\n" + actual:
            fail(f"{what}: the block is not a run of consecutive lines of {part.group(1)}")
for number, marker, lines in found:
    what = f"{doc}:{number}"
    if marker == "<!-- example -->":
        examples += 1
        run_transcript(lines, what)
    elif not re.match(r"^<!-- (file: \S+|part of: \S+|not run: .+) -->$", marker):
        fail(f"{what}: a block without <!-- file: PATH -->, <!-- part of: PATH -->, <!-- example --> or "
             "<!-- not run: REASON --> before it")
print(f"doc_blocks: {doc}: {files} file blocks, {examples} examples, {failures} failure(s)")
sys.exit(1 if failures else 0)
