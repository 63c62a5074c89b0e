#!/usr/bin/env bash
# Runs the knights demo on the compiled map and checks its transcript: the exact text against
# the checked-in golden file, and what it must mean (every state visited, weapons asked for by
# message and brought by the squire's global state, 20 updates).
#   demo_transcript.sh DEMO MAP.gbsp PLUGIN_DIR GOLDEN [--update]
set -euo pipefail
demo=$1 map=$2 plugins=$3 golden=$4
out=$("$demo" "$map" --plugins "$plugins")
if [[ "${5:-}" == "--update" ]]; then printf '%s\n' "$out" > "$golden"; exit 0; fi
fail() { echo "demo_transcript: $*" >&2; exit 1; }
[[ $(grep -c '^--- update ' <<<"$out") == 20 ]] || fail "expected 20 updates"
for state in Rest Eat Drink Train Fight; do
  grep -q "^knight \[$state\]: " <<<"$out" || fail "the knight never was in state $state"
done
for state in Rest Eat Drink; do
  grep -q "^squire \[$state\]: " <<<"$out" || fail "the squire never was in state $state"
done
asks=$(grep -c '^knight \[\(Train\|Fight\)\]: calls: "squire, my weapons!"' <<<"$out" || true)
brings=$(grep -c '^squire \[[A-Za-z]*\]: brings the weapons' <<<"$out" || true)
takes=$(grep -c '^knight \[\(Train\|Fight\)\]: takes the sword' <<<"$out" || true)
[[ $asks -ge 2 && $asks == "$brings" && $brings == "$takes" ]] || fail "asked $asks, brought $brings, taken $takes"
grep -q 'could not be handled' <<<"$out" && fail "a message was not handled"
diff -u "$golden" <(printf '%s\n' "$out") || fail "the transcript differs from $golden (rerun with --update after checking)"
echo "demo_transcript: ok ($asks weapon requests)"
