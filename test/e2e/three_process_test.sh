#!/usr/bin/env bash
# Three processes over the real links (docs/design.md §2.4): heave-sim (plant + emulated CAN devices, bus hub on
# unix:@NAME), heave-rig (firmware, --clock lockstep) and heave learn (host) over LCM udpm with ttl=0,
# inside a private network namespace of this script (lo up, 224.0.0.0/4 routed over it): no packet
# ever reaches the machine's real interfaces.
#
#   three_process_test.sh CASE HEAVE_SIM HEAVE_RIG HEAVE WORK_DIR PROBE SOURCE_DIR
#   learn       >= 300 flaps, reward improves clearly, policy seqs continuous, clean shutdown
#   resume      kill -9 heave learn mid-run: the rig finishes the period, ramps to centre, holds with
#               HOST_WATCHDOG; heave learn --resume carries on, no trial lost or doubled in the log
#   kill_sim    kill -9 heave-sim: the rig faults with SENSOR_TIMEOUT, drive disabled
#   bad_policy  malformed HEAVE_POLICY messages are rejected with a reason, the current policy runs on
#               (the probe plays an unsigned host: the rig runs with --allow-unsigned, the opt-in)
#   interrupt   SIGINT to heave learn while the rig centres (realtime clock) and while it runs: the rig
#               is stopped, the run flushed with its checkpoint, exit 0, a last line that says so
#   forged_unsigned  a rig without a key (--allow-unsigned) takes one forged HEAVE_POLICY far above the
#               host's seq: heave learn notices within 2 s, stops the rig, exits 1 naming it and signing
#   forged_signed    the same forgery against a signed rig: refused, the run carries on to its budget
#   disk_full   the run directory's file system fills mid-run: heave learn stops the rig at once (not
#               its host watchdog), exits 1 naming the write; the log resumes to the budget
#   excite      heave excite --lcm-url: against a rig without --raw it fails naming the flag; with it,
#               the flaps and the spin-down after them are one run of consecutive raw ticks in the
#               log, the spin-down as long as asked for in the rig's time, and heave sysid fits it
# Every case but bad_policy and forged_unsigned runs signed: heave keygen makes the key for both sides.
# Exit 0 pass, 1 fail, 77 skip (no network namespace here).
set -euo pipefail

if [[ $# -ne 7 ]]; then
  echo "usage: $0 learn|resume|kill_sim|bad_policy|interrupt|forged_unsigned|forged_signed|disk_full|excite HEAVE_SIM HEAVE_RIG HEAVE WORK_DIR PROBE SOURCE_DIR" >&2
  exit 2
fi
CASE=$1 SIM=$2 RIG=$3 HEAVE=$4 WORK=$5 PROBE=$6 SRC=$7

if [[ -z ${HEAVE_E2E_NETNS:-} ]]; then
  # Root may create a network namespace directly; anyone else needs a user namespace too. disk_full
  # also mounts a small tmpfs, in a mount namespace of its own.
  m=""
  [[ $CASE == disk_full ]] && m="m"
  for ns in "-n$m" "-rn$m"; do
    if unshare $ns true 2>/dev/null; then
      HEAVE_E2E_NETNS=1 exec unshare $ns "$0" "$@"
    fi
  done
  echo "SKIP: cannot create a private network namespace (unshare -n / -rn refused); LCM multicast" \
       "must not run on this machine's real interfaces" >&2
  exit 77
fi
if ! ip link set lo up || ! ip route add 224.0.0.0/4 dev lo; then
  echo "SKIP: cannot bring lo up / route multicast over it inside the namespace" >&2
  exit 77
fi

URL="udpm://239.255.76.67:7667?ttl=0"
BUS="unix:@heave-e2e-$CASE-$$"
ROOT=$(cd "$SRC/../.." && pwd)
rm -rf "$WORK"
mkdir -p "$WORK"
cd "$WORK"
declare -A PIDS=()

cleanup() {
  for name in "${!PIDS[@]}"; do kill -KILL "${PIDS[$name]}" 2>/dev/null || true; done
}
trap cleanup EXIT

fail() {
  echo "FAIL ($CASE): $*" >&2
  for f in "$WORK"/*.log; do echo "----- $(basename "$f") (tail)" >&2; tail -n 25 "$f" >&2; done
  exit 1
}
note() { echo "[$CASE $(date +%T)] $*"; }

# Waits (up to $2 s) until command $1 succeeds.
wait_for() {
  local what=$1 timeout=$2 t=0
  until eval "$what"; do
    sleep 0.1
    t=$((t + 1))
    ((t <= timeout * 10)) || return 1
  done
}

# Waits for process $1 (name in PIDS) to exit within $2 s; sets EXIT_CODE.
wait_exit() {
  local name=$1 timeout=$2 pid=${PIDS[$1]} t=0
  while kill -0 "$pid" 2>/dev/null; do
    sleep 0.1
    t=$((t + 1))
    if ((t > timeout * 10)); then fail "$name did not exit within $timeout s"; fi
  done
  set +e
  wait "$pid"
  EXIT_CODE=$?
  set -e
  unset "PIDS[$name]"
}

start_sim() {
  "$SIM" --bus "$BUS" --seed 3 > sim.log 2>&1 &
  PIDS[sim]=$!
  wait_for "grep -qs serving sim.log" 10 || fail "heave-sim did not start"
}

# The shipped rig config, with the host watchdog shortened so a dead host is noticed within a few
# simulated periods (the rig's clock is simulated time in lockstep).
rig_config() {
  sed -e "s/^host_watchdog_s = [0-9.]*/host_watchdog_s = ${1}/" "$ROOT/firmware/config/rig.toml" > rig.toml
  grep -q "^host_watchdog_s = ${1} " rig.toml || fail "could not set host_watchdog_s in rig.toml"
}

# The link's key for both sides (docs/hardening.md), made by heave keygen as a user would.
KEY=$WORK/keys/rig.key
make_key() {
  [[ -f $KEY ]] || "$HEAVE" keygen --out "$KEY" > keygen.log 2>&1 || fail "heave keygen: $(cat keygen.log)"
}

# start_rig [--unsigned] [--clock C] ARGS...: signed with $KEY unless --unsigned (the opt-in).
start_rig() {
  local auth=(--key-file "$KEY") clock=lockstep
  if [[ ${1:-} == --unsigned ]]; then auth=(--allow-unsigned); shift; else make_key; fi
  if [[ ${1:-} == --clock ]]; then clock=$2; shift 2; fi
  "$RIG" --config rig.toml --bus "$BUS" --lcm-url "$URL" --clock "$clock" "${auth[@]}" "$@" --no-mlock > rig.log 2>&1 &
  PIDS[rig]=$!
  wait_for "grep -qs 'clock $clock' rig.log" 10 || fail "heave-rig did not start: $(tail -3 rig.log)"
}

# The shipped learn.toml, started from the smoothed square (half the rigid wing's optimum): on the
# quasi-steady plant the shipped start, the sine, is already near the optimum (docs/sim.md §4), so a
# learning gain is only measurable from a start with room to climb.
learn_config() {
  sed 's/^start = "sine" /start = "square"/' "$ROOT/host/config/learn.toml" > learn.toml
  grep -q '^start = "square"' learn.toml || fail "could not set start = square in learn.toml"
}

# start_learn FLAPS [--unsigned] [--out DIR]
start_learn() {
  local flaps=$1 auth=(--key-file "$KEY") out=run
  shift
  if [[ ${1:-} == --unsigned ]]; then auth=(); shift; else make_key; fi
  if [[ ${1:-} == --out ]]; then out=$2; shift 2; fi
  [[ -f learn.toml ]] || learn_config
  "$HEAVE" learn --config learn.toml --lcm-url "$URL" --out "$out" --flaps "$flaps" "${auth[@]}" > learn.log 2>&1 &
  PIDS[learn]=$!
}

flaps_logged() { [[ -f run/flaps.csv ]] && echo $(($(wc -l < run/flaps.csv) - 1)) || echo 0; }
# The flaps of the budget: flaps.csv without the priming rows (column 13 "use"; docs/design.md §6.2).
budget_flaps_logged() { [[ -f run/flaps.csv ]] && awk -F, 'NR > 1 && $13 != "priming"' run/flaps.csv | wc -l || echo 0; }

# SIGTERM the rig and the sim: both must exit 0, the rig with its drive disabled.
shutdown_rig_and_sim() {
  kill -TERM "${PIDS[rig]}"
  wait_exit rig 30
  ((EXIT_CODE == 0)) || fail "heave-rig exited $EXIT_CODE on SIGTERM"
  grep -q "drive disabled" rig.log || fail "heave-rig did not report its drive disabled"
  if [[ -n ${PIDS[sim]:-} ]]; then
    kill -TERM "${PIDS[sim]}"
    wait_exit sim 10
    ((EXIT_CODE == 0)) || fail "heave-sim exited $EXIT_CODE on SIGTERM"
  fi
  note "heave-rig and heave-sim stopped cleanly: $(grep 'stopped after' rig.log)"
}

case_learn() {
  rig_config 5.0
  start_sim
  start_rig --wait-policy
  local t0=$SECONDS
  start_learn 300
  wait_exit learn 280
  ((EXIT_CODE == 0)) || fail "heave learn exited $EXIT_CODE"
  grep -q "finished: flap budget of 300 reached" learn.log || fail "heave learn did not finish on its budget"
  note "heave learn: 300 flaps in $((SECONDS - t0)) s wall"
  "$PROBE" check-run run --min-flaps 300 --min-gain 5 || fail "run directory check"
  [[ -f run/checkpoint.toml && ! -f run/checkpoint.toml.tmp ]] || fail "no final checkpoint"
  grep -q "phase done" run/session.log || fail "session.log does not record the end of the run"
  # --wait-policy: every policy runs exactly one period, in order; none late, none overwritten unrun.
  ! grep -Eq "never ran|late policy|gap:" run/session.log || fail "late, skipped or lost flaps: $(grep -E 'never ran|late|gap:' run/session.log | head -3)"
  shutdown_rig_and_sim
}

case_resume() {
  rig_config 2.5
  start_sim
  start_rig --wait-policy
  start_learn 150
  wait_for '(( $(flaps_logged) >= 40 ))' 60 || fail "heave learn did not reach 40 flaps"
  "$PROBE" watch --lcm-url "$URL" --state READY --fault 16 --hold 1 --max-z 0.002 --timeout 60 > watch.log 2>&1 &
  PIDS[watch]=$!
  wait_for "grep -qs watching: watch.log" 10 || fail "the watcher did not hear the rig"
  kill -KILL "${PIDS[learn]}"
  wait_exit learn 5
  local killed_at
  killed_at=$(budget_flaps_logged)
  note "killed heave learn (SIGKILL) after $killed_at flaps (and $(($(flaps_logged) - killed_at)) priming flaps)"
  wait_exit watch 70
  ((EXIT_CODE == 0)) || fail "the rig did not stop and hold with HOST_WATCHDOG"
  # The watcher also checked that the period under way ended with its trial published (the rig's
  # period count is one past its last trial) and that the yoke held within 2 mm of the centre. The
  # ramp from the period's end (z = 0 there) is short: STOPPING may fall between two statuses.
  grep -Eq "RUNNING -> (STOPPING|READY)" watch.log || fail "the rig did not leave RUNNING"
  grep -q "READY.*fault 16 'HOST_WATCHDOG" watch.log || fail "the rig did not hold at the centre with HOST_WATCHDOG"
  grep -q "flags 2 " watch.log && note "the rig repeated the last policy (POLICY_LATE) until the watchdog fired"
  note "rig: $(grep '^held' watch.log)"
  "$HEAVE" learn --resume run --lcm-url "$URL" --key-file "$KEY" > resume.log 2>&1 &
  PIDS[learn]=$!
  wait_exit learn 280
  ((EXIT_CODE == 0)) || fail "heave learn --resume exited $EXIT_CODE"
  # The resume point is the log's count of budget flaps (priming's are not in it): flaps.csv may lack
  # the one flap logged just before the kill.
  local resumed_at
  resumed_at=$(sed -n 's/.*resume: \([0-9]*\) flaps.*/\1/p' run/session.log | head -n 1)
  [[ -n $resumed_at ]] && ((resumed_at == killed_at || resumed_at == killed_at + 1)) ||
    fail "the resume picked up at flap '${resumed_at}', not at $killed_at"
  "$PROBE" check-run run --min-flaps 150 || fail "run directory check after the resume"
  # The restart runs the policy loaded before START first (none overwritten, none late).
  ! grep -Eq "never ran|late policy|gap:" run/session.log || fail "after the resume: $(grep -E 'never ran|late|gap:' run/session.log | head -3)"
  note "resumed at flap $resumed_at; $(grep -c 'policy seq .* running' run/session.log) starts in session.log"
  shutdown_rig_and_sim
}

case_kill_sim() {
  rig_config 5.0
  start_sim
  start_rig --wait-policy
  start_learn 1000
  wait_for '(( $(flaps_logged) >= 20 ))' 60 || fail "heave learn did not reach 20 flaps"
  "$PROBE" watch --lcm-url "$URL" --state FAULT --fault 5 --hold 1 --timeout 30 > watch.log 2>&1 &
  PIDS[watch]=$!
  wait_for "grep -qs watching: watch.log" 10 || fail "the watcher did not hear the rig"
  kill -KILL "${PIDS[sim]}"
  wait_exit sim 5
  note "killed heave-sim (SIGKILL)"
  wait_exit watch 40
  ((EXIT_CODE == 0)) || fail "the rig did not fault with SENSOR_TIMEOUT"
  note "rig: $(grep '^held' watch.log)"
  # The host cannot clear a fault whose cause stays: it gives up, naming it, and exits 1.
  wait_exit learn 60
  ((EXIT_CODE == 1)) || fail "heave learn exited $EXIT_CODE with the rig faulted (expected 1)"
  grep -q "FAILED: rig fault not cleared.*SENSOR_TIMEOUT" learn.log || fail "heave learn did not name the fault"
  shutdown_rig_and_sim
}

case_excite() {
  rig_config 5.0
  start_sim
  start_rig
  local flaps=10 priming=10 spin_down=6
  # A rig that publishes no HEAVE_RAW: nothing to fit, and heave excite says so (exit 1).
  "$HEAVE" excite --lcm-url "$URL" --out run_no_raw --flaps 5 --spin-down 1 --key-file "$KEY" > excite_no_raw.log 2>&1 &
  PIDS[excite]=$!
  wait_exit excite 120
  ((EXIT_CODE == 1)) || fail "heave excite against a rig without --raw exited $EXIT_CODE (expected 1)"
  grep -q "FAILED: .*no raw samples.*--raw" excite_no_raw.log || fail "heave excite did not name --raw: $(tail -n 1 excite_no_raw.log)"
  kill -TERM "${PIDS[rig]}"
  wait_exit rig 30
  # Real time, as in the lab: a lockstep rig outruns its HEAVE_RAW stream and the log has gaps.
  start_rig --clock realtime --raw
  "$HEAVE" excite --lcm-url "$URL" --out run --flaps $flaps --spin-down $spin_down --key-file "$KEY" \
    > excite.log 2>&1 &
  PIDS[excite]=$!
  wait_exit excite 180
  ((EXIT_CODE == 0)) || fail "heave excite exited $EXIT_CODE"
  grep -q "heave excite: finished" excite.log || fail "heave excite did not finish: $(tail -n 2 excite.log)"
  ! grep -q "after the run were logged" excite.log || fail "the spin-down was cut short: $(tail -n 1 excite.log)"
  # The log's own raw samples: consecutive ticks, the flaps and the spin-down, in the rig's time (a
  # loaded machine's late ticks make z jump between samples, which heave sysid splits at, so the
  # stretches it fits are not the measure here; docs/sysid.md §2).
  "$PROBE" check-raw run --min-seconds $((flaps + priming + spin_down - 1)) --rest-seconds $spin_down \
    > raw_check.log 2>&1 || fail "the excitation's raw log: $(cat raw_check.log)"
  note "$(cat raw_check.log)"
  # heave-sim steps its plant one tick per SYNC, so the late ticks lost no plant time: --simulated-plant.
  "$HEAVE" sysid run --plant "$ROOT/sim/plants/rigid.toml" --out fitted.toml --no-plot --simulated-plant \
    > sysid.log 2>&1 ||
    fail "heave sysid of the excitation exited $?"
  note "$(grep -m1 "segment(s)" sysid.log)"
  [[ -s fitted.toml ]] || fail "heave sysid wrote no fitted plant"
  shutdown_rig_and_sim
}

case_bad_policy() {
  rig_config 5.0
  start_sim
  start_rig --unsigned  # free-running lockstep: with no new policy the rig repeats the current one
  "$PROBE" bad-policies --lcm-url "$URL" --timeout 30 > probe.log 2>&1 || fail "bad-policies"
  cat probe.log
  shutdown_rig_and_sim
}

# shellcheck source=three_process_link_cases.sh
source "$SRC/three_process_link_cases.sh"

case $CASE in
  learn) case_learn ;;
  resume) case_resume ;;
  kill_sim) case_kill_sim ;;
  bad_policy) case_bad_policy ;;
  interrupt) case_interrupt ;;
  forged_unsigned) case_forged_unsigned ;;
  forged_signed) case_forged_signed ;;
  disk_full) case_disk_full ;;
  excite) case_excite ;;
  *) echo "unknown case '$CASE' (expected learn, resume, kill_sim, bad_policy, interrupt, forged_unsigned," \
          "forged_signed, disk_full or excite)" >&2; exit 2 ;;
esac
note "PASS"
