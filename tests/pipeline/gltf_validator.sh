#!/usr/bin/env bash
# bspinfo --export-gltf output (.gltf and .glb, several maps, an empty scene) passes the
# Khronos glTF validator with no error and no warning. Skipped (exit 77) when node is missing
# or the npm package cannot be installed (no network): it must not break an offline build.
source "$(dirname "$0")/common.sh"
shift 4
command -v node >/dev/null || { echo "skip: node not installed"; exit 77; }
modules="$(dirname "$work")/npm-gltf-validator"
if [[ ! -d "$modules/node_modules/gltf-validator" ]]; then
  command -v npm >/dev/null || { echo "skip: npm not installed"; exit 77; }
  mkdir -p "$modules"
  if ! timeout 180 npm install --prefix "$modules" --no-audit --no-fund --no-save --silent gltf-validator >"$work/npm.log" 2>&1; then
    tail -5 "$work/npm.log"
    echo "skip: could not install the npm package gltf-validator"
    exit 77
  fi
fi

files=()
# The Quake .map too: it has brushes without polygons (nodes without a mesh) and texture
# coordinates (TEXCOORD_0).
for map in "$source"/maps/*.obj "$source"/maps/*.map "$@"; do
  name=$(basename "$map" | tr . _)
  "$bspc" "$map" -o "$work/$name.gbsp" -q
  "$bspinfo" "$work/$name.gbsp" --export-gltf "$work/$name.gltf" -q
  "$bspinfo" "$work/$name.gbsp" --export-gltf "$work/$name.glb" -q
  files+=("$work/$name.gltf" "$work/$name.glb")
done
node "$(dirname "$0")/validate_gltf.js" "$modules" "${files[@]}" || fail "the glTF validator reported errors or warnings"
finish
