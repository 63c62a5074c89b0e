#!/usr/bin/env bash
# bspc's heap on transparent huge pages (docs/cli.md, "Environment"): GBSP_HUGE_PAGES=1 runs
# the program again with glibc.malloc.hugetlb=1, =0 never, unset by the input's size (16 MiB);
# a user's own GLIBC_TUNABLES naming the tunable is kept; the output, the messages and the exit
# code are those of a run without it.
# usage: huge_pages.sh BSPC BSPINFO SOURCE WORK
source "$(dirname "$0")/../pipeline/common.sh"

modes=$(cat /sys/kernel/mm/transparent_hugepage/enabled 2>/dev/null || true)
if [[ $modes != *"[madvise]"* && $modes != *"[always]"* ]]; then
  echo "SKIP: the kernel offers no transparent huge pages ($modes)"
  exit 77
fi
glibc=$(getconf GNU_LIBC_VERSION 2>/dev/null | awk '{print $2}')
if [[ -z $glibc ]] || ! printf '2.35\n%s\n' "$glibc" | sort -V -C; then
  echo "SKIP: not glibc 2.35 or later ($glibc)"
  exit 77
fi
map="$source/maps/hall.map"
heap() { grep -o 'heap on .*' "$work/err" || true; }

expect_code 0 "GBSP_HUGE_PAGES=1" -- env GBSP_HUGE_PAGES=1 "$bspc" "$map" -v --no-provenance -o "$work/huge.gbsp"
[[ $(heap) == "heap on transparent huge pages (glibc.malloc.hugetlb=1)" ]] || fail "GBSP_HUGE_PAGES=1: $(heap)"
expect_code 0 "GBSP_HUGE_PAGES=0" -- env GBSP_HUGE_PAGES=0 "$bspc" "$map" -v --no-provenance -o "$work/plain.gbsp"
[[ $(heap) == "heap on 4 KiB pages" ]] || fail "GBSP_HUGE_PAGES=0: $(heap)"
cmp -s "$work/huge.gbsp" "$work/plain.gbsp" && pass "the same bytes on either heap" || fail "the .gbsp differs on huge pages"

# Unset: by the input's size. A small map stays on 4 KiB pages; an OBJ of over 16 MiB (a cube
# and 16 MiB of comment lines) runs on huge pages.
expect_code 0 "unset, small input" -- env -u GBSP_HUGE_PAGES "$bspc" "$map" -v --no-provenance -o "$work/small.gbsp"
[[ $(heap) == "heap on 4 KiB pages" ]] || fail "unset, small input: $(heap)"
cp "$source/maps/hall.obj" "$work/large.obj"
{ yes '# padding line of a large input, read and ignored by the parser' || true; } | head -c $((17 << 20)) >>"$work/large.obj"
expect_code 0 "unset, large input" -- env -u GBSP_HUGE_PAGES "$bspc" "$work/large.obj" -v --no-provenance -o "$work/large.gbsp"
[[ $(heap) == "heap on transparent huge pages (glibc.malloc.hugetlb=1)" ]] || fail "unset, large input: $(heap)"

# A user's own setting of the tunable is theirs; other tunables are kept beside it.
expect_code 0 "GLIBC_TUNABLES names it" -- env GBSP_HUGE_PAGES=1 GLIBC_TUNABLES=glibc.malloc.hugetlb=0 "$bspc" "$map" -v -o "$work/user.gbsp"
[[ $(heap) == "heap on 4 KiB pages" ]] || fail "a user's glibc.malloc.hugetlb=0: $(heap)"
expect_code 0 "other tunables" -- env GBSP_HUGE_PAGES=1 GLIBC_TUNABLES=glibc.malloc.arena_max=2 "$bspc" "$map" -v -o "$work/other.gbsp"
[[ $(heap) == "heap on transparent huge pages (glibc.malloc.hugetlb=1)" ]] || fail "beside another tunable: $(heap)"

# A failing run fails the same way: one message, the same exit code.
printf 'v 0 0 0\nv 1 0 0\nf 1 2 9\n' >"$work/bad.obj"
code0=0 code1=0
env GBSP_HUGE_PAGES=0 "$bspc" "$work/bad.obj" -o "$work/bad0.gbsp" 2>"$work/err0" || code0=$?
env GBSP_HUGE_PAGES=1 "$bspc" "$work/bad.obj" -o "$work/bad1.gbsp" 2>"$work/err1" || code1=$?
[[ $code0 -ne 0 && $code0 -eq $code1 ]] && pass "bad input: exit $code1 on either heap" || fail "bad input: exit $code0 vs $code1"
sed "s/bad[01]\.gbsp/bad.gbsp/" "$work/err0" >"$work/e0"
sed "s/bad[01]\.gbsp/bad.gbsp/" "$work/err1" >"$work/e1"
cmp -s "$work/e0" "$work/e1" && pass "bad input: the same message" || fail "bad input: messages differ: $(cat "$work/e0") / $(cat "$work/e1")"
finish
