#!/usr/bin/env bash
# The README's test command: install dependencies, build with warnings as errors, run every test.
# Each stage prints its wall time, so a slow CI run says where the time went (the whole run must
# stay under 60 min on 2 cores).
set -euo pipefail
cd "$(dirname "$0")/.."
start_all=$SECONDS
stage() {  # name command...: run one stage, then print how long it took
  local name=$1 start=$SECONDS
  shift
  "$@"
  echo "test.sh: $name took $((SECONDS - start)) s (total $((SECONDS - start_all)) s)"
}
stage setup scripts/setup.sh --cross   # also the cross toolchains and package tools: ctest labels cross, deploy
stage configure cmake --preset ci
stage build cmake --build --preset ci
stage ctest ctest --preset ci
stage tidy scripts/tidy.sh build/ci   # clang-tidy with .clang-tidy over the project's sources
stage asan scripts/sanitize.sh asan   # ASan+UBSan over unit/integration tests (docs/hardening.md)
stage tsan scripts/sanitize.sh tsan   # TSan over the threaded ones
# Every libFuzzer target 30 s from its seed corpus, with a fixed seed: each run of this command
# tries the same inputs, so a red run is a regression, not a lucky find (docs/hardening.md; long,
# exploring runs: scripts/fuzz.sh 1800).
stage fuzz env HEAVE_FUZZ_SEED=1 scripts/fuzz.sh 30
