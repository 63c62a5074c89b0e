#!/usr/bin/env bash
# Hostile files and a careless file system never cost a user a file (issue 13,
# docs/exit-codes.md "Files"): temporaries that cannot be planted, outputs that collide with
# inputs or each other, non-regular files, all-or-nothing commits, file size limits, a full or
# closed stderr and stdout, and option values that are not numbers.
source "$(dirname "$0")/common.sh"
set +e
hall="$source/maps/hall.obj"
cd "$work"
cp "$hall" m.obj
listing() { ls -A "$1" | tr '\n' ' ' | sed 's/ $//'; }

# --- temporaries ---------------------------------------------------------------------
# A symlink planted where the old scheme put its temporary (OUT.tmp.PID) is never written through.
printf 'victim\n' >victim.txt
bash -c 'ln -s victim.txt out.gbsp.tmp.$$; ln -s victim.txt .out.gbsp.gbsp-tmp.$$; exec "$0" m.obj -o out.gbsp -q' "$bspc"
code=$?
[[ $code -eq 0 ]] || fail "planted symlink: exit $code"
[[ "$(cat victim.txt)" == victim ]] && pass "a planted symlink is not followed" || fail "the symlink's target was overwritten"
rm -f out.gbsp.tmp.* .out.gbsp.gbsp-tmp.*

# The temporary's name: hidden, recognisable, with the PID and a random part.
mkdir -p slow
# A stale temporary of a dead process is removed by the next run on the same output; one of a
# live process (this shell) and one of another output are left alone.
sleep 0 & dead=$!; wait $dead
touch "slow/.map.gbsp.gbsp-tmp.$dead.0123456789abcdef" "slow/.map.gbsp.gbsp-tmp.$$.0123456789abcdef" \
      "slow/.other.gbsp.gbsp-tmp.$dead.0123456789abcdef"
"$bspc" m.obj -o slow/map.gbsp -q || fail "stale temporaries: exit $?"
got=$(listing slow)
want=".map.gbsp.gbsp-tmp.$$.0123456789abcdef .other.gbsp.gbsp-tmp.$dead.0123456789abcdef map.gbsp"
[[ "$got" == "$want" ]] && pass "stale temporaries of dead processes removed" || fail "stale temporaries: folder holds '$got', expected '$want'"

# --- collisions: exit 2, nothing touched ---------------------------------------------
cp m.obj m.before
"$bspc" m.obj -o out.gbsp -q
cp out.gbsp out.before
collide() {
  local what=$1
  shift
  expect_code 2 "$what" -- "$bspc" "$@"
  grep -q "^bspc: error: .*same file" "$work/err" || fail "$what: no 'same file' error: $(head -c 300 "$work/err")"
  cmp -s m.obj m.before || { fail "$what: the input was changed"; cp m.before m.obj; }
  cmp -s out.gbsp out.before || { fail "$what: out.gbsp was changed"; cp out.before out.gbsp; }
}
collide "-o is the input" m.obj -o m.obj
collide "-o is the input spelled differently" m.obj -o ./m.obj
ln -f m.obj hard.obj; collide "-o is a hard link to the input" m.obj -o hard.obj
ln -sf m.obj link.gbsp; collide "-o is a symlink to the input" m.obj -o link.gbsp
collide "-MF is the input" m.obj -o x.gbsp -MF m.obj
collide "--stats-json is the output" m.obj -o out.gbsp --stats-json out.gbsp
collide "-MF is the output" m.obj -o out.gbsp -MF out.gbsp
collide "-MF and --stats-json are one new file" m.obj -o new.gbsp -MF new.x --stats-json ./new.x
[[ ! -e new.gbsp && ! -e x.gbsp ]] || fail "a collision wrote an output"
printf '{"entities": []}\n' >m.ents.json
collide "-o is the manifest beside the map" m.obj -o m.ents.json
rm -f m.ents.json
"$bspc" m.obj -o info.gbsp -q
expect_code 2 "bspinfo --svg is its input" -- "$bspinfo" info.gbsp --svg info.gbsp
grep -q "same file" "$work/err" || fail "bspinfo collision message"

# --- non-regular outputs: exit 5, refused ----------------------------------------------
# A character device of our own: run as root, a broken bspc must not be able to replace the
# machine's /dev/null (it would, with -o /dev/null).
device=/dev/null
if [[ $EUID -eq 0 ]] && mknod "$work/null" c 1 3 2>/dev/null; then device="$work/null"; fi
expect_code 5 "-o a character device" -- "$bspc" m.obj -o "$device"
grep -q "character device, not a regular file" "$work/err" || fail "-o device message: $(cat "$work/err")"
[[ -c "$device" ]] || fail "$device is no longer a device"
mkfifo fifo.gbsp
expect_code 5 "-o FIFO" -- timeout 20 "$bspc" m.obj -o fifo.gbsp
grep -q "FIFO" "$work/err" || fail "-o FIFO message"
[[ -p fifo.gbsp ]] || fail "the FIFO was replaced"
mkdir -p folder.gbsp
expect_code 5 "-o folder" -- "$bspc" m.obj -o folder.gbsp
grep -q "is a folder" "$work/err" || fail "-o folder message"
expect_code 5 "-MF a character device" -- "$bspc" m.obj -o out.gbsp -MF "$device"
cmp -s out.gbsp out.before || fail "-MF device: out.gbsp was replaced"
[[ -c "$device" ]] || fail "-MF: $device is no longer a device"

# --- all or nothing --------------------------------------------------------------------
printf 'old\n' >out.gbsp
cp out.gbsp out.old
expect_code 5 "-MF in a missing folder" -- "$bspc" m.obj -o out.gbsp -MF no/dir/x.d
cmp -s out.gbsp out.old && pass "a failed depfile leaves the old output" || fail "a failed depfile replaced out.gbsp"
expect_code 5 "--stats-json in a missing folder" -- "$bspc" m.obj -o out.gbsp --stats-json no/dir/s.json -MD
cmp -s out.gbsp out.old || fail "a failed --stats-json replaced out.gbsp"
[[ ! -e out.gbsp.d ]] || fail "a failed --stats-json still wrote the depfile"
[[ -z "$(ls -A | grep gbsp-tmp)" ]] || fail "temporaries left: $(ls -A | grep gbsp-tmp)"

# --- file size limit: exit 5, temporary removed -----------------------------------------
mkdir -p limit
printf 'old\n' >limit/map.gbsp
(ulimit -f 4; exec "$bspc" m.obj -o limit/map.gbsp -q) 2>"$work/err"
code=$?
[[ $code -eq 5 ]] && pass "SIGXFSZ: exit 5" || fail "ulimit -f: exit $code, expected 5"
grep -q "too large" "$work/err" || fail "ulimit -f: message: $(cat "$work/err")"
[[ "$(listing limit)" == "map.gbsp" && "$(cat limit/map.gbsp)" == old ]] || fail "ulimit -f: folder holds '$(listing limit)'"

# --- stderr that cannot be written -------------------------------------------------------
"$bspc" m.obj -o e1.gbsp 2>/dev/full; code=$?
[[ $code -eq 0 && -s e1.gbsp ]] && pass "2>/dev/full: exit 0" || fail "2>/dev/full: exit $code"
"$bspc" m.obj -o e2.gbsp 2>&-; code=$?
[[ $code -eq 0 && -s e2.gbsp ]] && pass "2>&-: exit 0" || fail "2>&-: exit $code"
cmp -s e1.gbsp e2.gbsp || fail "2>&-: the output differs (a message went into it?)"
"$bspc" missing.obj -o e3.gbsp 2>&-; code=$?
[[ $code -eq 5 ]] || fail "2>&- with a missing input: exit $code, expected 5"
"$bspinfo" info.gbsp 2>/dev/full >/dev/null; code=$?
[[ $code -eq 0 ]] || fail "bspinfo 2>/dev/full: exit $code"

# --- stdout that cannot be written: exit 5 with a message ---------------------------------
for mode in "" "--json" "--draw-order 0,-4,2" "--draw-order 0,-4,2 --json" "--canonical" "--dot" "--entities" "--canonical-dump -" "--verify"; do
  # shellcheck disable=SC2086
  "$bspinfo" info.gbsp $mode >/dev/full 2>"$work/err"; code=$?
  [[ $code -eq 5 ]] && pass "bspinfo $mode >/dev/full: exit 5" || fail "bspinfo $mode >/dev/full: exit $code"
  grep -q "^bspinfo: error: standard output: cannot write" "$work/err" || fail "bspinfo $mode >/dev/full: no message"
  # shellcheck disable=SC2086
  "$bspinfo" info.gbsp $mode >&- 2>/dev/null; code=$?
  [[ $code -eq 5 ]] || fail "bspinfo $mode >&-: exit $code"
done

# --- bad option values: exit 2 -------------------------------------------------------------
expect_code 2 "--split-weight nan" -- "$bspc" m.obj -o w.gbsp --split-weight nan
expect_code 2 "--coplanar-weight nan" -- "$bspc" m.obj -o w.gbsp --coplanar-weight nan
expect_code 2 "--balance-weight inf" -- "$bspc" m.obj -o w.gbsp --balance-weight inf
expect_code 2 "GBSP_SPLIT_WEIGHT=nan" -- env GBSP_SPLIT_WEIGHT=nan "$bspc" m.obj -o w.gbsp
expect_code 2 "-o ''" -- "$bspc" m.obj -o ''
expect_code 2 "-MF ''" -- "$bspc" m.obj -o w.gbsp -MF ''
[[ ! -e w.gbsp ]] || fail "a bad option value still wrote an output"
expect_code 2 "--draw-order 1,2,3," -- "$bspinfo" info.gbsp --draw-order 1,2,3,
expect_code 2 "--draw-order ''" -- "$bspinfo" info.gbsp --draw-order ''
expect_code 2 "--svg ''" -- "$bspinfo" info.gbsp --svg ''

# --- glTF buffers behind symbolic links: never read outside the model's folder -----------
cube="$source/tests/bad/gltf/good_cube.gltf"
mkdir -p model outside
payload=$(grep -o '"uri": "data:[^"]*' "$cube" | sed 's/.*base64,//')
printf '%s' "$payload" | base64 -d >outside/secret.bin
cp outside/secret.bin model/cube.bin
sed 's|"uri": "data:[^"]*"|"uri": "cube.bin"|' "$cube" >model/plain.gltf
expect_code 0 "glTF with a buffer file in its folder" -- "$bspc" model/plain.gltf -o model/plain.gbsp -q
ln -s ../outside/secret.bin model/link.bin
sed 's|"uri": "data:[^"]*"|"uri": "link.bin"|' "$cube" >model/link.gltf
expect_code 3 "glTF buffer symlinked outside" -- "$bspc" model/link.gltf -o model/link.gbsp -MD
grep -q "outside the model's folder" "$work/err" || fail "symlinked buffer: message: $(head -c 300 "$work/err")"
ln -s ../outside model/sub
sed 's|"uri": "data:[^"]*"|"uri": "sub/secret.bin"|' "$cube" >model/sub.gltf
expect_code 3 "glTF buffer in a symlinked folder outside" -- "$bspc" model/sub.gltf -o model/sub.gbsp -MD
grep -q "outside the model's folder" "$work/err" || fail "symlinked folder: message: $(head -c 300 "$work/err")"
[[ ! -e model/link.gbsp && ! -e model/sub.gbsp && ! -e model/link.gbsp.d ]] || fail "a symlinked buffer still wrote an output"
ln -s cube.bin model/inside.bin
sed 's|"uri": "data:[^"]*"|"uri": "inside.bin"|' "$cube" >model/inside.gltf
expect_code 0 "glTF buffer symlinked inside the folder" -- "$bspc" model/inside.gltf -o model/inside.gbsp -q

# --- plugins are probed in a child process: a bad one is exit 3 with a clear message -------
hostile=${5:-}
if [[ -n "$hostile" && -d "$hostile" ]]; then
  probe() {
    local kind=$1 fragment=$2
    GBSP_PLUGIN_TIMEOUT=2 expect_code 3 "plugin $kind" -- timeout 60 "$bspc" m.obj -o plugin.gbsp --plugin "$hostile/libhostile_$kind.so"
    grep -q -- "$fragment" "$work/err" || fail "plugin $kind: message: $(head -c 300 "$work/err")"
    [[ ! -e plugin.gbsp ]] || fail "plugin $kind: an output was written"
  }
  probe data_symbol "'gbsp_plugin_info' is a data symbol, not a function"
  probe crash "the plugin crashed while its descriptors were read (signal 11"
  probe hang "the plugin did not answer within 2 s"
  probe bad_utf8 "/title: the string is not valid UTF-8"
else
  echo "note: no hostile plugins given; plugin probe cases not run"
fi
expect_code 5 "--plugin names a folder" -- "$bspc" m.obj -o plugin.gbsp --plugin model
grep -q "model: is a folder, not a plugin file" "$work/err" || fail "--plugin folder: message: $(cat "$work/err")"
ln -s /dev/zero zero.so
expect_code 5 "--plugin names /dev/zero" -- "$bspc" m.obj -o plugin.gbsp --plugin zero.so
grep -q "zero.so: is a character device, not a plugin file" "$work/err" || fail "--plugin /dev/zero: message: $(cat "$work/err")"

# --- quadratic paths stopped: a 50,000-state ring and a condition of 450,000 names ---------
cp "$source/tests/bad/entities/bad_origin.obj" ring.obj
awk 'BEGIN { n = 50000
  printf "{\"version\": 1, \"entities\": [{\"classname\": \"guard\", \"name\": \"g\", \"fsm\": {\"name\": \"ring\", \"initial\": \"S0\", \"states\": ["
  for (i = 0; i < n; i++) printf "%s{\"name\": \"S%d\", \"execute\": \"act%d\"}", (i ? ", " : ""), i, i
  printf "], \"transitions\": ["
  for (i = 0; i < n; i++) printf "%s{\"from\": \"S%d\", \"condition\": \"c%d\", \"to\": \"S%d\"}", (i ? ", " : ""), i, i, (i + 1) % n
  printf "]}}]}\n" }' >ring.ents.json
start=$SECONDS
expect_code 0 "a state machine ring of 50,000 states" -- timeout 60 "$bspc" ring.obj --entities ring.ents.json -o ring.gbsp --allow-unknown-classes -q
(( SECONDS - start <= 5 )) || fail "the 50,000-state ring took $((SECONDS - start)) s (near-linear expected)"
awk 'BEGIN { printf "{\"version\": 1, \"entities\": [{\"classname\": \"guard\", \"fsm\": {\"name\": \"big\", \"initial\": \"A\", \"states\": [{\"name\": \"A\"}, {\"name\": \"B\", \"final\": true}], \"transitions\": [{\"from\": \"A\", \"to\": \"B\", \"condition\": \""
  for (i = 0; i < 450000; i++) printf "%sn%d", (i ? " || " : ""), i
  printf "\"}]}}]}\n" }' >bigcond.ents.json
start=$SECONDS
expect_code 3 "a condition of 450,000 distinct names" -- timeout 60 "$bspc" ring.obj --entities bigcond.ents.json -o big.gbsp --allow-unknown-classes
(( SECONDS - start <= 10 )) || fail "the 450,000-name condition took $((SECONDS - start)) s (stopped at the limit expected)"
grep -q "the condition has more than 4096 operations (the limit)" "$work/err" || fail "long condition: message: $(head -c 300 "$work/err")"
(( $(wc -c <"$work/err") < 2000 )) || fail "long condition: the message echoes the whole condition ($(wc -c <"$work/err") bytes)"

# A non-convex face of 100,000 vertices (a saw tooth): stopped by the partition's documented
# vertex limit in well under a second, not partitioned for minutes.
awk 'BEGIN { n = 100000; print "o saw"
  for (i = 0; i < n; i++) printf "v %d %s 0\n", i, (i % 2 ? "2" : "1")
  printf "v %d 0 0\nv 0 0 0\nf", n - 1
  for (i = 1; i <= n + 2; i++) printf " %d", i
  print "" }' >saw.obj
start=$SECONDS
expect_code 3 "a non-convex face of 100,000 vertices" -- timeout 60 "$bspc" saw.obj -o saw.gbsp
(( SECONDS - start <= 10 )) || fail "the 100,000-vertex face took $((SECONDS - start)) s"
grep -q "faces of more than 4096 vertices are split only when convex and planar (the limit)" "$work/err" ||
  fail "100,000-vertex face: message: $(head -c 300 "$work/err")"

# --- non-regular inputs: refused before a byte is read (exit 5) ----------------------------
mkfifo fifo.obj
expect_code 5 "a FIFO as the map" -- timeout 20 "$bspc" fifo.obj -o fifo-in.gbsp
grep -q "fifo.obj: is a FIFO (named pipe), not a regular file" "$work/err" || fail "FIFO input: message: $(cat "$work/err")"
ln -s /dev/zero zero.obj
expect_code 5 "/dev/zero as the map" -- timeout 20 "$bspc" zero.obj -o zero.gbsp
grep -q "is a character device, not a regular file" "$work/err" || fail "/dev/zero map: message: $(cat "$work/err")"
expect_code 5 "/dev/zero as the manifest" -- timeout 20 "$bspc" m.obj -o zero.gbsp --entities /dev/zero
expect_code 5 "a FIFO as the manifest" -- timeout 20 "$bspc" m.obj -o zero.gbsp --entities fifo.obj
expect_code 5 "/dev/zero as the .gbsp" -- timeout 20 "$bspinfo" /dev/zero
grep -q "is a character device, not a regular file" "$work/err" || fail "/dev/zero .gbsp: message: $(cat "$work/err")"
expect_code 5 "a FIFO as the .gbsp" -- timeout 20 "$bspinfo" fifo.obj

finish
