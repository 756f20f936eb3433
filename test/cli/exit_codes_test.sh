#!/usr/bin/env bash
# The one exit-code table of heave, heave-rig and heave-sim (README "Exit codes",
# common/include/heave/common/exit_code.hpp): at least one case per code, and the usage errors a
# new user met, each naming the flag or word that was wrong.
#   exit_codes_test.sh HEAVE HEAVE_SIM HEAVE_RIG SCRATCH_DIR
set -uo pipefail
heave=$1 heave_sim=$2 heave_rig=$3 out=$4
rm -rf "$out" && mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }

# expect CODE PATTERN CMD...: exit CODE and PATTERN (grep -E) on stdout + stderr ("" = anything).
expect() {
  local code=$1 pattern=$2
  shift 2
  "$@" >"$out/output" 2>&1
  local rc=$?
  [[ $rc -eq $code ]] || fail "$*: exit $rc, expected $code ($(head -c 600 "$out/output"))"
  [[ -z $pattern ]] || grep -Eq -- "$pattern" "$out/output" || fail "$*: output lacks '$pattern': $(head -c 600 "$out/output")"
}

# 0: success, --version of every program included (heave-sim needs no --bus for it).
expect 0 "valid +yes" "$heave" waveform --preset sine
expect 0 "^heave-sim [0-9]" "$heave_sim" --version
expect 0 "^heave-rig [0-9]" "$heave_rig" --version
# 1: the work failed: a real bus that cannot be opened.
expect 1 "socketcan" "$heave_sim" --bus socketcan:heave-none0 --duration 0.01
# 2: bad usage, the flag named.
expect 2 "--bus: 'foo' is no bus URI" "$heave_sim" --bus foo
expect 2 "--bus: 'foo' is no bus URI" "$heave_rig" --bus foo --no-mlock
expect 2 "--bus is required|--bus \(unix" "$heave_sim"
expect 2 "--duration" "$heave_sim" --bus unix:@heave-exit-codes --duration -1
expect 2 "--seed: '-1' is not a seed" "$heave_sim" --bus unix:@heave-exit-codes --seed -1
expect 2 "--seed: '-1' is not a seed" "$heave" demo --seed -1 --flaps 2 --no-plot --out "$out/demo"
[[ ! -e $out/demo ]] || fail "demo --seed -1 wrote a run directory"
expect 2 "--seed: '-1' is not a seed" "$heave" simulate --preset sine --seed -1
expect 2 "--optimum: 0.0* is not a reward" "$heave" evaluate --optimum 0 --trace "$out/trace.csv" </dev/null
expect 2 "--optimum scales the --trace file" "$heave" evaluate --optimum 2 </dev/null
expect 2 "unknown command 'learnn' for 'heave' \(did you mean 'learn'\?\)" "$heave" learnn
expect 2 "unknown flag '--total-varience' for 'heave reshape' \(did you mean --total-variance\?\)" \
  "$heave" reshape --grad 10,2 --total-varience 0.1
expect 2 "unknown flag '--total-varience' for 'heave simulate'" "$heave" simulate --total-varience 3
expect 2 "unknown command 'lern' for 'heave bench' \(did you mean 'learn'\?\)" "$heave" bench lern
# 3: the policy breaks the rig's limits, in heave waveform and in both modes of heave simulate.
expect 3 "valid +no" "$heave" waveform --params 0,0,0,0,0
expect 3 "the waveform is invalid" "$heave" simulate --params 0,0,0,0,0 --flaps 1
expect 3 "the rig rejects the waveform" "$heave" simulate --preset square --period 0.3 --amplitude 0.05 --flaps 1
# 4: the rig did not answer in time (memq:// is LCM's in-process provider: nobody else is on it).
expect 4 "no HEAVE_STATUS" "$heave" rig-status --lcm-url memq:// --timeout 0.05
echo "exit codes ok"
