#!/usr/bin/env bash
# The README's test command: install dependencies, build with warnings as errors, run every test.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --cross   # also the cross toolchains and package tools: ctest labels cross, deploy
cmake --preset ci
cmake --build --preset ci
ctest --preset ci
scripts/tidy.sh build/ci   # clang-tidy with .clang-tidy over the project's sources (about 5 min on 2 cores)
scripts/sanitize.sh   # ASan+UBSan over unit/integration tests, TSan over the threaded ones (docs/hardening.md)
# Every libFuzzer target 30 s from its seed corpus, with a fixed seed: each run of this command
# tries the same inputs, so a red run is a regression, not a lucky find (docs/hardening.md; long,
# exploring runs: scripts/fuzz.sh 1800).
HEAVE_FUZZ_SEED=1 scripts/fuzz.sh 30
