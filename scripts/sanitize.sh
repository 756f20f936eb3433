#!/usr/bin/env bash
# Sanitizer runs (docs/hardening.md): the unit, integration, physics and CLI tests under ASan +
# UBSan (asan preset), and the tests that exercise the LCM thread and the tick's hand-offs under
# TSan (tsan preset). Any sanitizer report fails the run: reports are written to
# <build dir>/sanitizer-reports/ (child processes such as heave-rig and heave-sim included), and
# the run fails when that directory is not empty afterwards, whatever the tests' exit codes.
#   scripts/sanitize.sh            both (build/asan, build/tsan)
#   scripts/sanitize.sh asan|tsan  one of them
#   HEAVE_BUILD_PREFIX=build- scripts/sanitize.sh   build in build-asan/, build-tsan/ instead
set -euo pipefail
cd "$(dirname "$0")/.."
which=${1:-all}
[[ "$which" == all || "$which" == asan || "$which" == tsan ]] ||
  { echo "sanitize.sh: expected asan, tsan or nothing, got '$which'" >&2; exit 2; }
prefix=${HEAVE_BUILD_PREFIX:-build/}

# ASan: the labels of the asan test preset (everything but deploy/cross/e2e-only shell tests).
# Not the `learning` label: those are learning outcomes, minutes of the same session, learner and
# simulated-rig code that the integration tests run under ASan in seconds (SessionLongRun runs
# 50,000 flaps of it), so they would add time, not code. Nor `fit`: a whole Ceres fit of a logged
# run (sysid.cli) takes minutes under ASan; the fit's model and cost run under it in sysid_model_test.
asan_labels='unit|integration|physics|cli'
asan_skip_labels='learning|fit'
# The TSan subset: the LCM thread (LcmLink), the 1 kHz loop with its device thread, the lock-free
# queues and triple buffer between them, the candump recorder (its ring and writer thread), and
# heave-rig + heave-sim as processes (built with TSan), and the fit's Jacobian columns differenced on
# two threads (SegmentCost).
tsan_targets=(spsc_queue_test control_loop_test lcm_link_test signed_link_test rig_sim_e2e_test canopen_candump_test sysid_segment_cost_test heave-rig heave-sim)
tsan_tests='^(SpscQueue|Wakeup|TripleBuffer|ControlLoop|LatencyHistogram|LcmLink[A-Za-z]*|SignedLink|UnsignedLink|RigSimProcesses|Candump|SegmentCost)\.'

check_reports() {
  local dir=$1
  compgen -G "$dir/*" >/dev/null || return 0
  echo "sanitize.sh: sanitizer reports in $dir:" >&2
  for f in "$dir"/*; do echo "--- $f" >&2; head -n 80 "$f" >&2; done
  return 1
}

run() {  # preset [build targets...]
  local preset=$1; shift
  local dir=$prefix$preset
  local reports=$PWD/$dir/sanitizer-reports
  cmake --preset "$preset" -B "$dir" >/dev/null
  if [[ $# -gt 0 ]]; then cmake --build "$dir" -j2 --target "$@"; else cmake --build "$dir" -j2; fi
  rm -rf "$reports"; mkdir -p "$reports"
  local rc=0
  if [[ "$preset" == tsan ]]; then
    TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:log_path=$reports/tsan" \
      ctest --test-dir "$dir" -j2 --timeout 900 --output-on-failure -R "$tsan_tests" || rc=$?
  else
    ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:log_path=$reports/asan" \
    UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:log_path=$reports/ubsan" \
      ctest --test-dir "$dir" -j2 --timeout 900 --output-on-failure -L "$asan_labels" -LE "$asan_skip_labels" || rc=$?
  fi
  check_reports "$reports" || rc=1
  [[ $rc -eq 0 ]] || { echo "sanitize.sh: $preset FAILED" >&2; return 1; }
  echo "sanitize.sh: $preset clean"
}

[[ "$which" == tsan ]] || run asan
[[ "$which" == asan ]] || run tsan "${tsan_targets[@]}"
