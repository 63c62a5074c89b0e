#!/usr/bin/env bash
# The shared Quake levels in their glTF forms: gltf_mapgen writes each as .glb, as Draco .glb
# and as the same triangles in OBJ (positions on a 1/64 grid, as an exporter writing binary32
# would), and bspc compiles
# them with leaves, CSG and --verify: 0 violations (box traces too), solid and empty leaves; and
# each as an exporter writes it (gltf_mapgen --exporter: node transforms, entities as nodes),
# which must seal and verify, its Draco and reordered versions giving the same bytes.
# Skipped (exit 0, "skip") when the shared folder is absent.
# usage: shared_levels.sh BSPC BSPINFO SOURCE WORK GLTF_MAPGEN QUAKE_MAPS
source "$(dirname "$0")/../pipeline/common.sh"
mapgen=$5 quake=$6
levels=0
for level in qbspfeatures q1_mountain retrojam1_ericw; do
  [[ -f "$quake/$level.obj" ]] || continue
  levels=$((levels + 1))
  "$mapgen" map "$quake/$level.obj" "$work" "$level" --round >"$work/gen.out" 2>&1 ||
    { fail "$level: gltf_mapgen: $(cat "$work/gen.out")"; continue; }
  for form in tri.obj glb draco.glb; do
    expect_code 0 "$level.$form compiles and verifies" -- "$bspc" "$work/$level.$form" -o "$work/$level.gbsp" --verify \
      --vis fast --stats-json "$work/$level.json"
    grep -q "exact oracle.*: 0 violations" "$work/err" && pass "$level.$form: 0 violations" ||
      fail "$level.$form: $(grep 'exact oracle' "$work/err")"
    grep -qE "box traces +[1-9][0-9]* tested +0 violations" "$work/err" && pass "$level.$form: box traces checked" ||
      fail "$level.$form: $(grep 'box traces' "$work/err")"
    python3 - "$work/$level.json" <<'PY' && pass "$level.$form: solid and empty leaves" || fail "$level.$form: $(head -c 600 "$work/$level.json")"
import json, sys
s = json.load(open(sys.argv[1]))
leaves = {c["contents"]: c["leaves"] for c in s["models"][0]["leaves_by_contents"]}
assert leaves.get("solid", 0) > 100 and leaves.get("empty", 0) > 100, leaves
assert s["counts"]["fragments"] > 0 and "hidden_fragments" in s["counts"], s["counts"]
assert s["verify"]["total_violations"] == 0, s["verify"]
PY
  done
  # As an exporter writes the level: every brush a node at its centre, its positions binary32
  # relative to it, the point entities as nodes with extras. It seals (as its .map and .obj do),
  # verifies, and the Draco-lossless and the shuffled-triangle versions give the same bytes.
  [[ -f "$quake/$level.entities.json" ]] || continue
  "$mapgen" map "$quake/$level.obj" "$work" "$level-exported" --exporter --entities "$quake/$level.entities.json" \
    >"$work/gen.out" 2>&1 || { fail "$level: gltf_mapgen --exporter: $(cat "$work/gen.out")"; continue; }
  hashes=()
  for form in glb draco.glb shuffled.glb; do
    expect_code 0 "$level-exported.$form seals, compiles and verifies" -- "$bspc" "$work/$level-exported.$form" \
      -o "$work/$level-exported.gbsp" --verify --vis fast --stats-json "$work/$level-exported.json"
    python3 - "$work/$level-exported.json" <<'PY' && pass "$level-exported.$form: sealed, 0 violations" || fail "$level-exported.$form: $(head -c 600 "$work/$level-exported.json")"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["leak"] == {"checked": True, "leaked": False}, s["leak"]
assert s["counts"]["inside_leaves"] > 100 and s["counts"]["filled_leaves"] > 0, s["counts"]
assert s["verify"]["total_violations"] == 0, s["verify"]
PY
    hashes+=("$("$bspinfo" "$work/$level-exported.gbsp" --canonical)")
  done
  [[ "${hashes[0]}" == "${hashes[1]}" && "${hashes[0]}" == "${hashes[2]}" ]] &&
    pass "$level-exported: plain, Draco and shuffled give the same bytes" ||
    fail "$level-exported: canonical hashes differ: ${hashes[*]}"
done
[[ $levels -gt 0 ]] || { echo "skip: no shared levels in $quake"; exit 0; }
finish
