#!/usr/bin/env bash
# clang-tidy with the root .clang-tidy over the project's own sources, from a build's compile
# database (docs/design.md §8.3). Any finding fails (WarningsAsErrors).
#   scripts/tidy.sh [BUILD_DIR] [PATH_REGEX]   default build/ci, every library and executable
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/ci}
filter=${2:-'/(common|config|auth|canopen|sim|firmware|host|simrig)/'}
[[ -f "$build/compile_commands.json" ]] ||
  { echo "tidy.sh: no $build/compile_commands.json (configure first: cmake --preset ci)" >&2; exit 2; }
command -v run-clang-tidy >/dev/null || { echo "tidy.sh: run-clang-tidy not found (Debian's clang-tidy)" >&2; exit 2; }
run-clang-tidy -quiet -p "$build" -j "$(nproc)" "$filter"
