#!/usr/bin/env bash
# Installs the Debian 12 packages gbsp needs to build and test, only those missing.
# Uses sudo when not run as root. Safe to run again: installs nothing when all is present.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libcgal-dev libgmp-dev libmpfr-dev libboost-dev
  libopenmesh-dev
  libtinygltf-dev nlohmann-json3-dev
  libdraco-dev draco
  libcli11-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libtbb-dev zlib1g-dev
  libssl-dev  # libcrypto's SHA-256 for bspinfo --canonical
  python3 python3-jsonschema
  clang libclang-rt-14-dev clang-format
  universal-ctags  # function lengths for tests/pipeline/function_length.py
  chromium  # the viewer page's tests run it headless (tests/browser/chromium.py)
)

missing=()
for package in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$package" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$package")
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

as_root=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "setup: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  as_root=(sudo)
fi

echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -qq
"${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
