#!/usr/bin/env bash
# heave learn's run directory as a new user meets it (docs/design.md §6.3), over LCM udpm (ttl=0)
# inside a private network namespace, as test/e2e/three_process_test.sh:
#  - a start that failed (no rig) leaves a directory that neither blocks a new start nor a resume:
#    the resume of a run that never sent a policy is a fresh start with its config.toml;
#  - resuming a finished run says it is finished and moves nothing;
#  - --resume RUN --flaps N extends the budget to N flaps;
#  - a demo's config.toml runs with heave learn --config as it is;
#  - a start policy the rig refuses is exit 3 (the README's exit-code table).
#   learn_resume_test.sh HEAVE HEAVE_SIM HEAVE_RIG SOURCE_DIR WORK_DIR
# Exit 0 pass, 1 fail, 77 skip (no network namespace here).
set -euo pipefail
HEAVE=$1 SIM=$2 RIG=$3 SRC=$4 WORK=$5

if [[ -z ${HEAVE_E2E_NETNS:-} ]]; then
  for ns in "-n" "-rn"; do
    if unshare $ns true 2>/dev/null; then HEAVE_E2E_NETNS=1 exec unshare $ns "$0" "$@"; fi
  done
  echo "SKIP: cannot create a private network namespace (unshare -n / -rn refused)" >&2
  exit 77
fi
if ! ip link set lo up || ! ip route add 224.0.0.0/4 dev lo; then
  echo "SKIP: cannot bring lo up / route multicast over it inside the namespace" >&2
  exit 77
fi

URL="udpm://239.255.76.67:7667?ttl=0"
BUS="unix:@heave-learn-resume-$$"
rm -rf "$WORK" && mkdir -p "$WORK" && cd "$WORK"
declare -A PIDS=()
cleanup() { for name in "${!PIDS[@]}"; do kill -KILL "${PIDS[$name]}" 2>/dev/null || true; done; }
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  for f in "$WORK"/*.log; do echo "----- $(basename "$f") (tail)" >&2; tail -n 15 "$f" >&2; done
  exit 1
}
wait_for() {
  local what=$1 t=0
  until eval "$what"; do
    sleep 0.1
    t=$((t + 1))
    ((t <= $2 * 10)) || return 1
  done
}
# learn LOG ARGS...: runs heave learn to its end; sets RC.
learn() {
  local log=$1
  shift
  set +e
  timeout 120 "$HEAVE" learn --lcm-url "$URL" --quiet "$@" >"$log" 2>&1
  RC=$?
  set -e
}
budget_rows() { awk -F, 'NR > 1 && $13 != "priming"' run/flaps.csv | wc -l; }

# No priming (not what is tested here) and a short wait for a rig that is not there.
sed -e 's/^max_flaps = 300 /max_flaps = 0 /' -e 's/^rig_timeout_s = 5.0 /rig_timeout_s = 1.0 /' \
  "$SRC/host/config/learn.toml" >learn.toml
grep -q '^rig_timeout_s = 1.0 ' learn.toml || fail "could not shorten link.rig_timeout_s in learn.toml"

# 1. A failed start: no rig. It leaves config.toml and no checkpoint.
learn start1.log --config learn.toml --out run --flaps 30
((RC == 1)) || fail "heave learn without a rig exited $RC, expected 1"
grep -q "no HEAVE_STATUS" start1.log || fail "the failed start did not say why"
[[ -f run/config.toml && ! -f run/checkpoint.toml ]] || fail "the failed start left no config.toml, or a checkpoint"
# 2. A new start into it is not refused ("already exists ... or --resume").
learn start2.log --config learn.toml --out run --flaps 30
! grep -q "already exists" start2.log || fail "a new start into a run that never started was refused"
((RC == 1)) || fail "the second start without a rig exited $RC, expected 1"
# 3. Its resume is a fresh start, not "no checkpoint.toml".
learn resume0.log --resume run
grep -q "never sent a policy (no checkpoint.toml): starting it afresh" resume0.log ||
  fail "the resume of a run that never started was not a fresh start: $(cat resume0.log)"

# 4. With a rig: the resumed (fresh) run goes to its 30-flap budget.
sed "s/^host_watchdog_s = [0-9.]*/host_watchdog_s = 5.0/" "$SRC/firmware/config/rig.toml" >rig.toml
"$SIM" --bus "$BUS" --seed 3 >sim.log 2>&1 &
PIDS[sim]=$!
wait_for "grep -qs serving sim.log" 10 || fail "heave-sim did not start"
unsigned=()  # signing is not what is tested here (docs/hardening.md)
"$RIG" --help | grep -q -- --allow-unsigned && unsigned=(--allow-unsigned)
"$RIG" --config rig.toml --bus "$BUS" --lcm-url "$URL" --clock lockstep --wait-policy --no-mlock "${unsigned[@]}" \
  >rig.log 2>&1 &
PIDS[rig]=$!
wait_for "grep -qs 'clock lockstep' rig.log" 10 || fail "heave-rig did not start"
learn run30.log --resume run
((RC == 0)) || fail "heave learn --resume (fresh) exited $RC"
grep -q "finished: flap budget of 30 reached" run30.log || fail "the run did not end on its budget of 30"
# The rig finishes the period under way after STOP: the budget's last flap may land just after the
# session saw the rig stop (29), never more than one past it.
n30=$(budget_rows)
((n30 >= 29 && n30 <= 31)) || fail "$n30 flaps logged for a budget of 30"
[[ -f run/finished.toml ]] || fail "no finished.toml after the run ended on its budget"
# 5. Resuming the finished run says so and moves nothing.
sum=$(md5sum run/flaps.csv run/trials.csv run/events.lcmlog)
learn again.log --resume run
((RC == 0)) || fail "resuming a finished run exited $RC"
grep -q "is finished (flap budget of 30 reached after [0-9]* flaps): nothing to resume" again.log ||
  fail "resuming a finished run did not say it is finished: $(cat again.log)"
[[ $(md5sum run/flaps.csv run/trials.csv run/events.lcmlog) == "$sum" ]] || fail "resuming a finished run changed it"
learn low.log --resume run --flaps 20
((RC == 0)) && grep -q "is finished" low.log || fail "--flaps 20 on a finished 30-flap run: exit $RC, $(cat low.log)"
# 6. --flaps 40 extends the budget to 40 flaps.
learn run40.log --resume run --flaps 40
((RC == 0)) || fail "heave learn --resume --flaps 40 exited $RC"
grep -q "finished: flap budget of 40 reached" run40.log || fail "the extended run did not end on a budget of 40"
n40=$(budget_rows)
((n40 >= 39 && n40 <= 41 && n40 > n30)) || fail "$n40 flaps logged for a budget extended to 40"
grep -q "^max_flaps = 40" run/config.toml || fail "config.toml does not hold the new budget"
grep -q "flap budget 30 -> 40" run/session.log || fail "session.log does not note the extension"
# 7. A demo's config.toml is a config heave learn runs as it is (config.toml's own header says so).
"$HEAVE" demo --flaps 2 --no-plot --out demo >demo.log 2>&1 || fail "heave demo exited $?"
set +e
timeout 60 "$HEAVE" learn --config demo/config.toml --out fromdemo --quiet >fromdemo.log 2>&1
RC=$?
set -e
((RC == 0)) && grep -q "finished: flap budget of 2 reached" fromdemo.log ||
  fail "heave learn --config DEMO/config.toml: exit $RC: $(cat fromdemo.log)"
# 8. A start policy the rig refuses (its max_amplitude_m below the policy's 0.05 m) is exit 3, the
# README's code for a policy beyond the rig's limits.
kill -TERM "${PIDS[rig]}"
wait "${PIDS[rig]}" || fail "heave-rig exited $? on SIGTERM"
sed -i 's/^max_amplitude_m = [0-9.]*/max_amplitude_m = 0.04/' rig.toml
grep -q '^max_amplitude_m = 0.04' rig.toml || fail "could not lower max_amplitude_m in rig.toml"
"$RIG" --config rig.toml --bus "$BUS" --lcm-url "$URL" --clock lockstep --wait-policy --no-mlock "${unsigned[@]}" \
  >rig2.log 2>&1 &
PIDS[rig]=$!
wait_for "grep -qs 'clock lockstep' rig2.log" 10 || fail "heave-rig (lower limit) did not start"
learn rejected.log --config learn.toml --out rejected --flaps 5
((RC == 3)) && grep -q "rejected the start policy" rejected.log ||
  fail "a start policy the rig refuses: exit $RC, expected 3: $(cat rejected.log)"
echo "learn resume ok: $n30 flaps, then $n40 after --flaps 40; a demo's config.toml runs; a refused start is exit 3"
kill -TERM "${PIDS[rig]}" "${PIDS[sim]}"
wait "${PIDS[rig]}" || fail "heave-rig exited $? on SIGTERM"
PIDS=()
