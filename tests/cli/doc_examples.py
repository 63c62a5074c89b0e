#!/usr/bin/env python3
"""Runs the example commands of the docs, so that docs and tools cannot drift apart.

In README.md, docs/cli.md, docs/entities.md, docs/verify.md and docs/quake-map.md, every fenced
block holding a command of the tools (a line whose command word is bspc, bspinfo, mapgen,
build/tools/..., make or cmp) must be preceded by one of these HTML comments (invisible when
rendered):

  <!-- example -->            run the block; it must exit 0
  <!-- example: levels -->    the same, with LEVELS set to the converted Quake levels' folder
                              (skipped when it is absent)
  <!-- not run: REASON -->    a synopsis or a command for the reader's own files

A block whose lines start with "$ " is a transcript: the commands follow "$ ", and every other
line (except "...") must appear in what they print (stdout and stderr, runs of spaces as one).
The EXAMPLES sections of man/*.1 run too. Each file's blocks run in order in one scratch folder
holding a copy of maps/ and examples/ and build/tools/ linked to the tools, so the commands run
as written from the repository root, and nothing is written into the sources.

usage: doc_examples.py TOOLS_DIR MAPGEN_DIR SOURCE_DIR WORK_DIR [LEVELS_DIR]"""
import os
import re
import shutil
import subprocess
import sys

tools, mapgen_dir, source, work = sys.argv[1:5]
levels = sys.argv[5] if len(sys.argv) > 5 and os.path.isdir(sys.argv[5]) else ""
DOCS = ["README.md", "docs/cli.md", "docs/entities.md", "docs/verify.md", "docs/quake-map.md"]
TOOL_WORDS = {"bspc", "bspinfo", "mapgen", "make", "cmp"}
failures = 0
ran = 0


def fail(message):
    global failures
    failures += 1
    print(f"doc_examples: FAIL: {message}")


def command_word(line):
    """The command word of a shell line: after "$ " and VAR=value assignments."""
    words = line.strip().removeprefix("$ ").split()
    while words and re.match(r"^[A-Za-z_][A-Za-z0-9_]*=", words[0]):
        words.pop(0)
    return words[0] if words else ""


def is_tool_command(line):
    word = command_word(line)
    return word in TOOL_WORDS or word.startswith("build/tools/")


def scratch(name):
    folder = os.path.join(work, re.sub(r"[^A-Za-z0-9]+", "_", name))
    shutil.rmtree(folder, ignore_errors=True)
    os.makedirs(os.path.join(folder, "build"))
    for sub in ["maps", "examples"]:
        shutil.copytree(os.path.join(source, sub), os.path.join(folder, sub))
    # build/tools/ as the docs name it: bspc, bspinfo and mapgen.
    os.makedirs(os.path.join(folder, "build", "tools"))
    for tool, where in [("bspc", tools), ("bspinfo", tools), ("mapgen", mapgen_dir)]:
        os.symlink(os.path.join(where, tool), os.path.join(folder, "build", "tools", tool))
    if levels:
        for entry in sorted(os.listdir(levels)):
            os.symlink(os.path.join(levels, entry), os.path.join(folder, entry))
    return folder


def run_script(script, cwd, what):
    global ran
    ran += 1
    env = dict(os.environ)
    env["PATH"] = os.path.join(cwd, "build", "tools") + os.pathsep + env.get("PATH", "")
    env.pop("GBSP_CHOOSER", None)
    if levels:
        env["LEVELS"] = levels
    if shutil.which("dot") is None:
        # Graphviz is not a dependency: its part of a pipe is replaced, the tools' part runs.
        script = re.sub(r"\| *dot [^|;\n]*", "| cat > /dev/null", script)
    result = subprocess.run(["bash", "-e", "-o", "pipefail", "-c", script], cwd=cwd, env=env,
                            capture_output=True, text=True, timeout=600)
    if result.returncode != 0:
        fail(f"{what}: exit {result.returncode}\n{script}\n--- stderr:\n{result.stderr[-2000:]}")
    return result.stdout + result.stderr


def squeeze(text):
    return re.sub(r"[ \t]+", " ", text.strip())


def run_block(lines, cwd, what):
    if any(line.startswith("$ ") for line in lines):
        # A transcript: each "$ " command with the lines it prints.
        commands, expected = [], []
        for line in lines:
            if line.startswith("$ "):
                commands.append(line[2:])
            elif line.strip() and line.strip() != "...":
                expected.append(line)
        output = squeeze(run_script("\n".join(commands), cwd, what)).split("\n")
        output = [squeeze(line) for line in output]
        for line in expected:
            if squeeze(line) not in output:
                fail(f"{what}: the docs show the line\n  {line}\nwhich the command does not print")
    else:
        run_script("\n".join(lines), cwd, what)


def check_markdown(doc):
    path = os.path.join(source, doc)
    with open(path) as f:
        text = f.read().split("\n")
    cwd = scratch(doc)
    blocks = 0
    i = 0
    while i < len(text):
        fence = re.match(r"^( *)```", text[i])
        if not fence:
            i += 1
            continue
        indent = len(fence.group(1))
        start = i
        i += 1
        lines = []
        while i < len(text) and not re.match(r"^ *```", text[i]):
            lines.append(text[i][indent:])
            i += 1
        i += 1
        if not any(is_tool_command(line) for line in lines):
            continue
        blocks += 1
        marker = text[start - 1].strip() if start > 0 else ""
        what = f"{doc}:{start + 1}"
        if marker == "<!-- example -->":
            run_block(lines, cwd, what)
        elif marker == "<!-- example: levels -->":
            if levels:
                run_block(lines, cwd, what)
            else:
                print(f"doc_examples: {what}: the converted levels are absent; skipped")
        elif marker.startswith("<!-- not run:") and marker.endswith("-->"):
            pass
        else:
            fail(f"{what}: a block of commands without <!-- example --> or <!-- not run: REASON --> before it")
    print(f"doc_examples: {doc}: {blocks} blocks with commands")


def check_man_page(page):
    with open(os.path.join(source, page)) as f:
        text = f.read()
    section = re.search(r"^\.SH EXAMPLES\n\.nf\n(.*?)^\.fi", text, re.S | re.M)
    if not section:
        fail(f"{page}: no EXAMPLES section")
        return
    lines = [line.replace("\\-", "-") for line in section.group(1).split("\n") if line.strip()]
    # The examples read maps/hall.obj and the files the earlier ones wrote into out/.
    cwd = scratch(page)
    os.makedirs(os.path.join(cwd, "out"))
    setup = "bspc maps/hall.obj -o out/hall.gbsp -q\n" if page != "man/bspc.1" else ""
    run_script(setup + "\n".join(lines), cwd, page)
    print(f"doc_examples: {page}: {len(lines)} example lines")


for doc in DOCS:
    check_markdown(doc)
for page in ["man/bspc.1", "man/bspinfo.1", "man/mapgen.1"]:
    check_man_page(page)
print(f"doc_examples: {ran} scripts run, {failures} failure(s)")
sys.exit(1 if failures else 0)
