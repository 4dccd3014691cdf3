#!/usr/bin/env bash
# The tree's C and C++ files in the style of .clang-format (clang-format 14, Debian's).
#   scripts/format.sh           formats every tracked .c, .h, .cpp and .hpp file in place
#   scripts/format.sh --check   changes nothing; lists the files that are not formatted, exit 1 if any
#                               (CI: scripts/test.sh, scripts/check.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format > /dev/null || { echo "format.sh: no clang-format (scripts/setup.sh installs it)"; exit 1; }
mapfile -t files < <(git ls-files '*.c' '*.h' '*.cpp' '*.hpp')
[ "${#files[@]}" -gt 0 ] || { echo "format.sh: no source files found (is this a git checkout?)"; exit 1; }
if [ "${1:-}" = "--check" ]; then
  # Two at a time, 16 files a process; --dry-run names each file and line that would change.
  report=$(printf '%s\0' "${files[@]}" | xargs -0 -P2 -n16 clang-format --dry-run 2>&1 || true)
  mapfile -t bad < <(printf '%s\n' "$report" | grep -oE '^[^:]+:[0-9]+:[0-9]+: (warning|error)' | cut -d: -f1 | sort -u)
  if [ "${#bad[@]}" -gt 0 ]; then
    echo "format.sh: ${#bad[@]} files are not formatted (scripts/format.sh formats them):"
    printf '  %s\n' "${bad[@]}"
    for f in "${bad[@]:0:3}"; do clang-format "$f" | diff -u "$f" - | head -20 || true; done
    exit 1
  fi
  echo "format.sh: all ${#files[@]} C and C++ files formatted"
else
  clang-format -i "${files[@]}"
  echo "format.sh: formatted ${#files[@]} files"
fi
