#!/usr/bin/env bash
# bspc and bspinfo on a map with submodels (docs/queries.md, docs/quake-map.md): queries with
# "model N" and --model N, an unknown model is a usage error naming it, bspinfo lists the
# models, --verify checks every model, --stats-json counts them.
source "$(dirname "$0")/../pipeline/common.sh"

expect_code 0 "compile the door map" -- "$bspc" "$source/maps/door.map" -o "$work/door.gbsp" \
  --verify --stats-json "$work/stats.json"
grep -q "model 1 (func_door): 0 violations" "$work/err" && pass "bspc verifies model 1" || fail "bspc: $(cat "$work/err")"
grep -q "2 submodels" "$work/err" && pass "summary counts the submodels" || fail "summary: $(cat "$work/err")"
python3 - "$work/stats.json" <<'PY' && pass "stats count the models" || fail "stats.json: $(cat "$work/stats.json")"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["counts"]["models"] == 3, s["counts"]
assert [m["classname"] for m in s["models"]] == ["worldspawn", "func_door", "trigger_once"], s["models"]
assert s["models"][1]["fragments"] == 6 and s["models"][2]["fragments"] == 0, s["models"]
assert s["verify"]["model_violations"] == 0
door = s["models"][1]
solid = [c for c in door["leaves_by_contents"] if c["contents"] == "solid"]
assert len(solid) == 1 and abs(solid[0]["volume"] - 16 * 64 * 96) <= 1e-3, door  # the door brush: 16 x 64 x 96
for m in s["models"]:
    lo, hi = m["volume_box"]["min"], m["volume_box"]["max"]
    box = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2])
    total = sum(c["volume"] for c in m["leaves_by_contents"])
    assert abs(total - box) <= 1e-6 * box + 1e-2, (m["index"], total, box)
assert s["models"][0]["hidden_fragments"] > 0 and door["hidden_fragments"] == 0, s["models"]
PY

# A door of two touching boxes (tests/maps/buried_door.map): the faces buried between them are
# hidden in its submodel, and --verify finds no violation in either model.
expect_code 0 "compile the buried door" -- "$bspc" "$source/tests/maps/buried_door.map" -o "$work/buried.gbsp" \
  --verify --stats-json "$work/buried.json"
grep -q "model 1 (func_door): 0 violations" "$work/err" && pass "bspc verifies the buried door" || fail "bspc: $(cat "$work/err")"
python3 - "$work/buried.json" <<'PY' && pass "the buried door's faces are hidden" || fail "buried.json: $(cat "$work/buried.json")"
import json, sys
s = json.load(open(sys.argv[1]))
door = s["models"][1]
assert door["classname"] == "func_door" and door["fragments"] == 10 and door["hidden_fragments"] == 2, door
assert s["verify"]["total_violations"] == 0 and s["verify"]["model_violations"] == 0, s["verify"]
PY

# Inside the door: (72, 0, 48) in the map is (0, 0, -48) in model 1 (origin 72 0 96).
cat >"$work/queries.txt" <<'QUERIES'
point 72 0 48
point 0 0 -48 model 1
point 0 0 -48 model 0
trace -40 0 -48 40 0 -48 model 1
point 0 0 32 model 2
QUERIES
expect_code 0 "queries with model N" -- "$bspinfo" "$work/door.gbsp" --query "$work/queries.txt"
sed -n 1p "$work/out" | grep -q '^{"query":"point","contents":"empty","leaf":[0-9]*}$' && pass "the world is empty in the door" || fail "line 1: $(sed -n 1p "$work/out")"
sed -n 2p "$work/out" | grep -q '^{"query":"point","contents":"solid","leaf":[0-9]*,"model":1}$' && pass "model 1 is solid there" || fail "line 2: $(sed -n 2p "$work/out")"
sed -n 3p "$work/out" | grep -q '"contents":"empty"' && pass "model 0 is the world" || fail "line 3: $(sed -n 3p "$work/out")"
sed -n 4p "$work/out" | grep -q '"fraction":0.399[0-9]*,"end":\[-8.03[0-9]*,0.0,-48.0\],"hit":true,"normal":\[-1.0,0.0,0.0\],"dist":8.0,"contents":"solid"' && pass "a trace hits the door's face" || fail "line 4: $(sed -n 4p "$work/out")"
sed -n 5p "$work/out" | grep -q '"contents":"trigger","leaf":[0-9]*,"model":2' && pass "the trigger's brush is its model's touch volume" || fail "line 5: $(sed -n 5p "$work/out")"
expect_code 0 "--point --model" -- "$bspinfo" "$work/door.gbsp" --point 0,0,-48 --model 1
grep -q '"contents":"solid"' "$work/out" && pass "--model 1" || fail "--model: $(cat "$work/out")"

printf 'point 0 0 0 model 3\n' >"$work/unknown.txt"
expect_code 2 "an unknown model" -- "$bspinfo" "$work/door.gbsp" --query "$work/unknown.txt"
grep -q "unknown.txt:1: model 3 does not exist: the file has models 0 (the world) to 2" "$work/err" && pass "names the model" || fail "message: $(cat "$work/err")"
printf 'point 0 0 0 model x\n' >"$work/word.txt"
expect_code 2 "a model that is no number" -- "$bspinfo" "$work/door.gbsp" --query "$work/word.txt"
grep -q "word.txt:1: 'model x': the model is not a whole number" "$work/err" && pass "names the word" || fail "message: $(cat "$work/err")"
expect_code 2 "--model past the last" -- "$bspinfo" "$work/door.gbsp" --point 0,0,0 --model 7
grep -q "door.gbsp: --model: model 7 does not exist" "$work/err" && pass "--model names the model" || fail "message: $(cat "$work/err")"
expect_code 2 "--model alone" -- "$bspinfo" "$work/door.gbsp" --model 1
grep -q -- "--model needs --point or --trace" "$work/err" && pass "--model needs a query" || fail "message: $(cat "$work/err")"
"$bspc" "$source/maps/hall.obj" -q -o "$work/hall.gbsp"
expect_code 2 "a model of a file without models" -- "$bspinfo" "$work/hall.gbsp" --point 0,0,1 --model 1
grep -q "the file has only model 0 (the world)" "$work/err" && pass "no models" || fail "message: $(cat "$work/err")"

# Statistics and --verify list every model.
expect_code 0 "statistics" -- "$bspinfo" "$work/door.gbsp"
grep -qE '^ +1  func_door +2 +6 +0 +0 +7  empty 6, solid 1$' "$work/out" && pass "model 1's line" || fail "statistics: $(cat "$work/out")"
sed -n '/^model volumes/,/^pvs/p' "$work/out" | sed -n '/func_door/,/trigger_once/p' | grep -qE '^ +solid +1 +98304\.0$' &&
  pass "model 1's solid volume is the door brush's" || fail "model volumes: $(cat "$work/out")"
grep -qE '^ +19  models ' "$work/out" && pass "the models lump is listed" || fail "lumps: $(cat "$work/out")"
expect_code 0 "statistics --json" -- "$bspinfo" "$work/door.gbsp" --json
python3 - "$work/out" "$work/stats.json" <<'PY' && pass "per-model volumes" || fail "bspinfo --json models: $(head -c 3000 "$work/out")"
import json, sys
d = json.load(open(sys.argv[1]))
compiled = json.load(open(sys.argv[2]))
models = d["models"]
# The world's line repeats the file's figures, volumes included.
world = models[0]
assert world["leaves_by_contents"] == d["leaves_by_contents"], world
assert world["volume_box"] == d["volume_box"] and world["outside_volume"] == d["outside_volume"]
assert world["hidden_fragments"] == d["hidden_fragments"] > 0 and world["polygons_hidden"] == d["polygons_hidden"]
# The door (model 1): its one solid leaf is the brush, 16 x 64 x 96, in the door's own box, the
# door's bounds (x -8..8, y -32..32, z -96..0 about its origin) grown by the margin.
door = models[1]
volumes = {c["contents"]: c["volume"] for c in door["leaves_by_contents"]}
assert abs(volumes["solid"] - 16 * 64 * 96) <= 1e-3, volumes
margin = 8 + 1e-3 * (16 ** 2 + 64 ** 2 + 96 ** 2) ** 0.5
expect_lo, expect_hi = [-8 - margin, -32 - margin, -96 - margin], [8 + margin, 32 + margin, margin]
for got, want in zip(door["volume_box"]["min"] + door["volume_box"]["max"], expect_lo + expect_hi):
    assert abs(got - want) <= 1e-9, (door["volume_box"], expect_lo, expect_hi)
for m in models:
    lo, hi = m["volume_box"]["min"], m["volume_box"]["max"]
    box = (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2])
    total = sum(c["volume"] for c in m["leaves_by_contents"])
    assert abs(total - box) <= 1e-6 * box + 1e-2, (m["index"], total, box)  # the cells tile the box
    assert m["fragments"] + m["hidden_fragments"] >= 0 and m["outside_volume"] <= box
# The trigger's brush (128 x 128 x 64) is its model's trigger leaves; nothing of it is drawn.
trigger = {c["contents"]: c["volume"] for c in models[2]["leaves_by_contents"]}
assert sorted(trigger) == ["empty", "trigger"] and abs(trigger["trigger"] - 128 * 128 * 64) <= 1e-3, models[2]
assert models[2]["fragments"] == 0 and models[2]["hidden_fragments"] == 6, models[2]
# bspc --stats-json reports the same figures.
for a, b in zip(models, compiled["models"]):
    assert a["leaves_by_contents"] == b["leaves_by_contents"], (a, b)
    assert a["volume_box"] == b["volume_box"] and a["hidden_fragments"] == b["hidden_fragments"], (a, b)
PY
expect_code 0 "--verify" -- "$bspinfo" "$work/door.gbsp" --verify
grep -q "^model 2: 0 violations$" "$work/out" && pass "--verify checks model 2" || fail "verify: $(cat "$work/out")"
expect_code 0 "--verify --json" -- "$bspinfo" "$work/door.gbsp" --verify --json
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['ok'] and [m['index'] for m in d['models']]==[1,2]" "$work/out" &&
  pass "--verify --json lists the models" || fail "verify json: $(head -c 300 "$work/out")"

# A damaged models lump: bspinfo refuses the file with the decoder's message (exit 3).
python3 - "$work/door.gbsp" "$work/damaged.gbsp" <<'PY'
import struct, sys, zlib
data = bytearray(open(sys.argv[1], "rb").read())
count = struct.unpack_from("<I", data, 8)[0]
for i in range(count):
    e = 16 + 32 * i
    kind, size_, offset, length = struct.unpack_from("<IIQQ", data, e)
    if kind == 19:
        struct.pack_into("<I", data, offset, 99)  # 99 models in a lump that holds 2
        struct.pack_into("<I", data, e + 24, zlib.crc32(bytes(data[offset:offset + length])) & 0xFFFFFFFF)
open(sys.argv[2], "wb").write(data)
PY
expect_code 3 "a damaged models lump" -- "$bspinfo" "$work/damaged.gbsp"
grep -q "damaged.gbsp: lump models, model 3: the lump ends inside its record" "$work/err" && pass "names the lump" || fail "message: $(cat "$work/err")"
# A brush entity without drawn faces (a func_wall of an origin brush only) in a hall 8192
# units long: its model has no geometry and gets the epsilon of none, so --verify passes (it
# once declared the world's 4.1e-6, above the 3.8e-6 the oracle allows a file without
# vertices) in bspc and in bspinfo.
box() {  # x0 y0 z0 x1 y1 z1 texture: a box brush, Quake standard format
  echo "{"
  echo "( $1 0 0 ) ( $1 1 0 ) ( $1 0 1 ) $7 0 0 0 1 1"
  echo "( $4 0 0 ) ( $4 0 1 ) ( $4 1 0 ) $7 0 0 0 1 1"
  echo "( 0 $2 0 ) ( 0 $2 1 ) ( 1 $2 0 ) $7 0 0 0 1 1"
  echo "( 0 $5 0 ) ( 1 $5 0 ) ( 0 $5 1 ) $7 0 0 0 1 1"
  echo "( 0 0 $3 ) ( 1 0 $3 ) ( 0 1 $3 ) $7 0 0 0 1 1"
  echo "( 0 0 $6 ) ( 0 1 $6 ) ( 1 0 $6 ) $7 0 0 0 1 1"
  echo "}"
}
{
  echo '{ "classname" "worldspawn"'  # a closed hall 8192 long, its walls 16 thick
  box -4096 -80 -80 4096 80 -64 wall
  box -4096 -80 64 4096 80 80 wall
  box -4096 -80 -64 -4080 80 64 wall
  box 4080 -80 -64 4096 80 64 wall
  box -4080 -80 -64 4080 -64 64 wall
  box -4080 64 -64 4080 80 64 wall
  echo '}'
  echo '{ "classname" "func_wall"'
  box 0 0 0 16 16 16 origin
  echo '}'
} >"$work/faceless.map"
expect_code 0 "a faceless brush entity verifies in bspc" -- "$bspc" "$work/faceless.map" -o "$work/faceless.gbsp" --verify
grep -q "model 1 (func_wall): 0 violations" "$work/err" && pass "bspc: the faceless model has 0 violations" ||
  fail "bspc: $(cat "$work/err")"
expect_code 0 "a faceless brush entity verifies in bspinfo" -- "$bspinfo" "$work/faceless.gbsp" --verify
finish
