#!/usr/bin/env bash
# The format version the documents state is the one bspc writes: the version field of a
# compiled map (bytes 4-7) against kGbspVersion, the title and header table of
# docs/gbsp-format.md, README.md's Documentation list and the codec header's first line.
source "$(dirname "$0")/common.sh"

"$bspc" "$source/maps/hall.obj" -o "$work/hall.gbsp" -q || { fail "bspc maps/hall.obj"; finish; }
written=$(od -An -tu4 -j4 -N4 "$work/hall.gbsp" | tr -d ' ')
header="$source/lib/gbsp/gbspfile/gbsp_format.h"
constant=$(sed -n 's/^inline constexpr uint32_t kGbspVersion = \([0-9]*\);$/\1/p' "$header")
oldest=$(sed -n 's/^inline constexpr uint32_t kGbspOldestReadableVersion = \([0-9]*\);$/\1/p' "$header")
[[ -n $written && $written == "$constant" ]] && pass "bspc writes version $written (kGbspVersion)" ||
  fail "bspc writes version '$written', kGbspVersion is '$constant'"
# "versions 1 to 3 are still read" (README, header) and "1 to 3 are still read" (the table).
range="$oldest to $((written - 1)) are still read"
[[ $((written - 1)) -eq $oldest ]] && range="$oldest is still read"
older="versions $range"
[[ $((written - 1)) -eq $oldest ]] && older="version $range"

check() {  # check FILE TEXT: FILE holds the line fragment TEXT
  if grep -qF -- "$2" "$source/$1"; then pass "$1 says: $2"; else
    fail "$1 does not say '$2' (bspc writes version $written)"
  fi
}
check docs/gbsp-format.md "# The .gbsp file format, version $written"
check docs/gbsp-format.md "| 4 | u32 | version | $written ($range) |"
check README.md "\`docs/gbsp-format.md\` — the .gbsp file format, version $written ($older)."
check lib/gbsp/gbspfile/gbsp_format.h "// The .gbsp file, version $written (docs/gbsp-format.md; $older)"
finish
