#!/usr/bin/env bash
# The tree's format is .clang-format's (docs/design.md §8.3), with Debian 12's clang-format 14.
#   scripts/format.sh           rewrite every tracked C++ file in place
#   scripts/format.sh --check   change nothing; list the files that differ and exit 1 (ctest format.clang_format)
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format >/dev/null || { echo "format.sh: clang-format not found (scripts/setup.sh installs it)" >&2; exit 2; }
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h')
[[ ${#files[@]} -gt 0 ]] || { echo "format.sh: no C++ files found (not a git checkout?)" >&2; exit 2; }
if [[ "${1:-}" == "--check" ]]; then
  bad=()
  for f in "${files[@]}"; do clang-format --dry-run -Werror "$f" >/dev/null 2>&1 || bad+=("$f"); done
  if [[ ${#bad[@]} -gt 0 ]]; then
    echo "format.sh: ${#bad[@]} of ${#files[@]} files differ from .clang-format (run scripts/format.sh):" >&2
    printf '  %s\n' "${bad[@]}" >&2
    exit 1
  fi
  echo "format.sh: all ${#files[@]} C++ files match .clang-format"
else
  clang-format -i "${files[@]}"
  echo "format.sh: formatted ${#files[@]} files"
fi
