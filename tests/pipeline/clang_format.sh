#!/usr/bin/env bash
# Every C++ source of the project is formatted with the .clang-format at the root
# (CONTRIBUTING.md): clang-format --dry-run -Werror on each; the first differences are shown.
set -uo pipefail
source_dir=$1
command -v clang-format >/dev/null || { echo "clang-format is missing (scripts/setup.sh installs it)"; exit 1; }
cd "$source_dir"
bad=0
while IFS= read -r -d '' file; do
  if ! clang-format --dry-run -Werror "$file" >/dev/null 2>&1; then
    bad=$((bad + 1))
    [[ $bad -le 5 ]] && clang-format --dry-run "$file" 2>&1 | head -4
  fi
done < <(find lib formats tools tests bench examples \( -name '*.cpp' -o -name '*.h' \) -print0 2>/dev/null | sort -z)
checked=$(find lib formats tools tests bench examples \( -name '*.cpp' -o -name '*.h' \) 2>/dev/null | wc -l)
echo "clang_format: $checked files, $bad not formatted (run: clang-format -i FILE)"
[[ $bad -eq 0 ]]
