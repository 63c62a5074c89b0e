#!/usr/bin/env bash
# Depfiles: what -MD / -MF write, and that Make (and Ninja when present) rebuild exactly when
# an input the tool read changes.
source "$(dirname "$0")/common.sh"

# A map in a folder whose name has a space: the depfile must escape it.
mkdir -p "$work/my maps" "$work/out"
cp "$source/maps/hall.obj" "$work/my maps/hall.obj"
cd "$work"
"$bspc" "my maps/hall.obj" -o out/hall.gbsp -MD -q
[[ -f out/hall.gbsp.d ]] || fail "-MD writes OUTPUT.d"
expected=$'out/hall.gbsp: \\\n  my\\ maps/hall.obj\n\nmy\\ maps/hall.obj:'
[[ "$(cat out/hall.gbsp.d)" == "$expected" ]] || fail "depfile content: $(cat out/hall.gbsp.d)"
grep -q "$work" out/hall.gbsp.d && fail "depfile turned relative paths absolute"

"$bspc" "my maps/hall.obj" -o out/b.gbsp -MF deps.d -q
[[ -f deps.d && ! -e out/b.gbsp.d ]] || fail "-MF FILE writes FILE (and implies -MD)"
head -1 deps.d | grep -q '^out/b.gbsp:' || fail "-MF depfile names the output as target"
"$bspc" "my maps/hall.obj" -o out/c.gbsp -MFdeps2.d -q
[[ -f deps2.d ]] || fail "-MFFILE (joined) works"
"$bspc" "my maps/hall.obj" -o out/d.gbsp -q
[[ ! -e out/d.gbsp.d ]] || fail "no depfile without -MD"

# Every file the compile read is listed: the map, plus whatever else the readers opened.
# (Checked against strace when available: every regular file opened under the work dir.)
if command -v strace >/dev/null; then
  strace -f -e trace=open,openat -o trace.txt "$bspc" "my maps/hall.obj" -o out/e.gbsp -MD -q
  while read -r opened; do
    grep -qF "$(printf '%s' "$opened" | sed 's/ /\\ /g')" out/e.gbsp.d || fail "read but not in the depfile: $opened"
  done < <(grep -v ENOENT trace.txt | grep -o '"my maps/[^"]*"' | tr -d '"' | sort -u)
fi

# bspinfo: a depfile for the first file it writes.
"$bspinfo" out/hall.gbsp --svg out/hall.svg -MD -q
[[ "$(head -1 out/hall.svg.d)" == 'out/hall.svg: \' ]] || fail "bspinfo depfile target"
grep -q '^  out/hall.gbsp$' out/hall.svg.d || fail "bspinfo depfile lists the .gbsp"

# Make: a real incremental build through maps/Makefile.
mkdir -p mk
cp "$source/maps/Makefile" mk/
cp "$source/maps/hall.obj" "$source/maps/seed_example.obj" mk/
run_make() { make --no-print-directory -s -C mk BSPC="$bspc" BSPINFO="$bspinfo" OUT="$work/mk/out" "$@"; }
run_make all
[[ -f mk/out/hall.gbsp && -f mk/out/hall.stats.txt && -f mk/out/seed_example.svg ]] || fail "make built the maps"
if run_make -q all; then pass "up to date after a build"; else fail "make -q: not up to date right after a build"; fi
sleep 1.1  # past the file system's time stamp granularity
touch mk/hall.obj
if run_make -q all; then fail "touching hall.obj did not make it out of date"; else pass "touching a map makes it out of date"; fi
before=$(stat -c %Y mk/out/seed_example.gbsp)
run_make all
[[ mk/out/hall.gbsp -nt mk/hall.obj ]] || fail "hall.gbsp rebuilt"
[[ $(stat -c %Y mk/out/seed_example.gbsp) == "$before" ]] || fail "seed_example.gbsp rebuilt though nothing it read changed"
run_make -q all || fail "not up to date after the rebuild"
# A dependency that the depfile alone knows about: an extra input named in the depfile,
# as an entity manifest would be. Touching it must rebuild; deleting it must not break make.
echo '{}' >mk/extra.json
printf '%s: extra.json\n\nextra.json:\n' "$work/mk/out/seed_example.gbsp" >mk/out/zz-extra.d
run_make all
run_make -q all || fail "not up to date after building with an extra depfile input"
sleep 1.1
touch mk/extra.json
if run_make -q all; then fail "touching an input listed in a depfile did not trigger a rebuild"; else pass "depfile inputs trigger rebuilds"; fi
run_make all
rm mk/extra.json
run_make all || fail "make fails after an input listed in a depfile was deleted"
rm mk/out/zz-extra.d

# Ninja, when installed: deps = gcc reads the same depfile.
if command -v ninja >/dev/null; then
  mkdir -p nj
  cp "$source/maps/hall.obj" nj/
  cat >nj/build.ninja <<NINJA
rule bspc
  command = $bspc \$in -o \$out -MD -q
  depfile = \$out.d
  deps = gcc
build hall.gbsp: bspc hall.obj
NINJA
  (cd nj && ninja -d keepdepfile >/dev/null) || fail "ninja build"
  [[ "$(cd nj && ninja -n | tail -1)" == "ninja: no work to do." ]] || fail "ninja: not up to date after a build"
  [[ "$(cd nj && ninja -t deps hall.gbsp | grep -c hall.obj)" -ge 1 ]] || fail "ninja recorded the depfile"
  sleep 1.1
  touch nj/hall.obj
  [[ "$(cd nj && ninja -n | tail -1)" != "ninja: no work to do." ]] || fail "ninja: touching the map did not trigger a rebuild"
  pass "ninja reads the depfile"
else
  echo "note: ninja not installed; the Ninja case is skipped"
fi

# No depfile on failure.
printf 'o broken\nf 1 2 3\n' >broken.obj
"$bspc" broken.obj -o out/broken.gbsp -MD -q 2>/dev/null && fail "broken map compiled"
[[ ! -e out/broken.gbsp.d ]] || fail "a failed compile wrote a depfile"
finish
