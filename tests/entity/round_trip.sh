#!/usr/bin/env bash
# The tools end to end on the knights demo: manifest -> .gbsp -> JSON -> .gbsp gives the same
# bytes; the JSON dump is a fixed point; the manifest beside the map is found automatically;
# bspinfo --fsm prints DOT.
# A real Quake level (when QUAKE_DIR exists) compiles with its entity list and OBJ entity
# comments, and its dump compiles back to the same bytes with --no-map-entities.
#   round_trip.sh BSPC BSPINFO PLUGIN SOURCE_DIR WORK_DIR [QUAKE_DIR]
set -euo pipefail
bspc=$1 bspinfo=$2 plugin=$3 src=$4 work=$5 quake=${6:-}
fail() { echo "round_trip: $*" >&2; exit 1; }
rm -rf "$work" && mkdir -p "$work"
map=$src/maps/knights/knights.obj
"$bspc" "$map" --entities "$src/maps/knights/knights.ents.json" --plugin "$plugin" -q -o "$work/a.gbsp"
"$bspinfo" "$work/a.gbsp" --entities > "$work/a.json"
"$bspc" "$map" --entities "$work/a.json" --plugin "$plugin" -q -o "$work/b.gbsp"
cmp "$work/a.gbsp" "$work/b.gbsp" || fail "manifest -> gbsp -> JSON -> gbsp changed the bytes"
"$bspinfo" "$work/b.gbsp" --entities > "$work/b.json"
cmp "$work/a.json" "$work/b.json" || fail "the canonical JSON is not a fixed point"
# Without --plugin the manifest's declaration alone gives the same lump.
"$bspc" "$map" --entities "$work/a.json" -q -o "$work/c.gbsp"
cmp "$work/a.gbsp" "$work/c.gbsp" || fail "--plugin changed the output although the descriptors match"
# Found beside the map: <map>.ents.json.
cp "$map" "$work/knights.obj"
cp "$src/maps/knights/knights.ents.json" "$work/knights.ents.json"
"$bspc" "$work/knights.obj" -q -o "$work/d.gbsp"
cmp "$work/a.gbsp" "$work/d.gbsp" || fail "the manifest beside the map was not used"
# Same bytes for any thread count.
"$bspc" "$map" --entities "$work/a.json" --threads 1 -q -o "$work/e.gbsp"
cmp "$work/a.gbsp" "$work/e.gbsp" || fail "the output depends on the thread count"
"$bspinfo" "$work/a.gbsp" --fsm knight --dot > "$work/knight.dot"
grep -q '^digraph "knight" {' "$work/knight.dot" || fail "no DOT graph"
grep -q '"Rest" -> "Eat" \[label="rested && hungry"\]' "$work/knight.dot" || fail "a row is missing from the DOT graph"
set +e
"$bspinfo" "$work/a.gbsp" --fsm dragon --dot 2> "$work/err.txt"; rc=$?
set -e
[[ $rc == 3 ]] || fail "unknown --fsm gave exit $rc"
grep -q "no state machine named 'dragon' (the map has: knight, squire)" "$work/err.txt" || fail "unclear --fsm error"
if [[ -n "$quake" && -f "$quake/qbspfeatures.obj" ]]; then
  q=$quake/qbspfeatures
  "$bspc" "$q.obj" --entities "$q.entities.json" -q -o "$work/q1.gbsp"
  "$bspinfo" "$work/q1.gbsp" --entities > "$work/q1.json"
  listed=$(grep -c '"classname"' "$q.entities.json")
  comments=$(grep -c '^# entity ' "$q.obj")
  dumped=$(grep -c '"classname"' "$work/q1.json")
  [[ $dumped == $((listed + comments)) ]] || fail "qbspfeatures: $dumped entities dumped, expected $listed + $comments"
  "$bspc" "$q.obj" --entities "$work/q1.json" --no-map-entities -q -o "$work/q2.gbsp"
  cmp "$work/q1.gbsp" "$work/q2.gbsp" || fail "qbspfeatures: the entity dump did not compile back to the same bytes"
  echo "round_trip: qbspfeatures: $dumped entities"
fi
echo "round_trip: ok"
