#!/usr/bin/env bash
# heave monitor's page in headless Chromium (docs/monitor.md §6).
#   monitor_browser_test.sh CASE HEAVE_SIM HEAVE_RIG HEAVE WORK_DIR SOURCE_DIR
#   live    heave-sim, heave-rig (lockstep, --raw), heave learn and heave monitor as four processes
#           over LCM in a private network namespace (as test/e2e/three_process_test.sh); the page
#           must show >= 20 flaps while the run goes on, and at its end the run's own counts, the
#           last reward of trials.csv, the rig's state and both waveforms; a screenshot is kept
#   replay  heave monitor --run on a heave demo run directory: the same checks, no network needed
# Exit 0 pass, 1 fail, 77 skip (no chromium, or no network namespace for the live case).
set -euo pipefail

if [[ $# -ne 6 ]]; then
  echo "usage: $0 live|replay HEAVE_SIM HEAVE_RIG HEAVE WORK_DIR SOURCE_DIR" >&2
  exit 2
fi
CASE=$1 SIM=$2 RIG=$3 HEAVE=$4 WORK=$5 SRC=$6
ROOT=$(cd "$SRC/../.." && pwd)
MIN_LIVE_FLAPS=20  # what the page must show while the run is under way
LEARN_FLAPS=30     # the run's budget after priming: a short run, the CI's time is shared

CHROMIUM=$(command -v chromium || command -v chromium-browser || true)
if [[ -z $CHROMIUM ]]; then
  echo "SKIP: no chromium (Debian's chromium; scripts/setup.sh installs it)" >&2
  exit 77
fi

if [[ $CASE == live && -z ${HEAVE_E2E_NETNS:-} ]]; then
  for ns in "-n" "-rn"; do
    if unshare $ns true 2>/dev/null; then
      HEAVE_E2E_NETNS=1 exec unshare $ns "$0" "$@"
    fi
  done
  echo "SKIP: cannot create a private network namespace (unshare -n / -rn refused)" >&2
  exit 77
fi
if [[ $CASE == live ]] && { ! ip link set lo up || ! ip route add 224.0.0.0/4 dev lo; }; then
  echo "SKIP: cannot bring lo up / route multicast over it inside the namespace" >&2
  exit 77
fi

URL="udpm://239.255.76.67:7667?ttl=0"
BUS="unix:@heave-browser-$CASE-$$"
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
  for f in "$WORK"/*.log; do echo "----- $(basename "$f") (tail)" >&2; tail -n 15 "$f" >&2; done
  [[ -f $WORK/chrome-profile/timeout.html ]] && grep -o 'id="\(flaps-total\|flaps-missed\|state\)"[^<]*' "$WORK/chrome-profile/timeout.html" >&2
  exit 1
}
note() { echo "[$CASE $(date +%T)] $*"; }
wait_for() {
  local what=$1 timeout=$2 t=0
  until eval "$what"; do
    sleep 0.1
    t=$((t + 1))
    ((t <= timeout * 10)) || return 1
  done
}

# One page stays open in headless Chromium for the whole case, driven over the DevTools pipe
# (page_probe.py): it polls the DOM, dumps it and takes the screenshot. Runs in the background;
# the script hands it the end-of-run expectation through expect.js.
start_probe() {
  python3 "$SRC/page_probe.py" "$CHROMIUM" "$PAGE" "$WORK/chrome-profile" 150 "$@" > probe.log 2>&1 &
  PIDS[probe]=$!
}
probe_step() { wait_for "grep -qs '$1 done' probe.log || ! kill -0 ${PIDS[probe]} 2>/dev/null" "$2"; grep -q "$1 done" probe.log; }
# data-value of the element with id $2 in the dumped page $1 ("" when absent).
dom_value() { sed -n "s/.*id=\"$2\"[^>]*data-value=\"\([^\"]*\)\".*/\1/p" "$1" | head -n 1; }
el() { printf "document.getElementById('%s').dataset.value" "$1"; }
# True once the charts have been drawn from every update the page has had (monitor.js draws at
# the next animation frame, after the counts have changed).
DRAWN="document.body.dataset.drawn === document.body.dataset.updates"

start_monitor() {
  "$HEAVE" monitor "$@" --listen 127.0.0.1:0 > monitor.log 2>&1 &
  PIDS[monitor]=$!
  wait_for "grep -qs 'serving http' monitor.log" 10 || fail "heave monitor did not start"
  PAGE=$(sed -n 's/.*serving \(http:[^ ]*\).*/\1/p' monitor.log)
  note "heave monitor at $PAGE"
}

# The run's own files, and the page that must agree with them once it shows every flap and $2.
expect_end_of_run() {
  local run=$1 state=$2
  FLAPS_CSV=$(($(wc -l < "$run/flaps.csv") - 1))
  LEARN_CSV=$(awk -F, 'NR > 1 && $13 != "priming"' "$run/flaps.csv" | wc -l)
  REWARD_CSV=$(tail -n 1 "$run/trials.csv" | cut -d, -f4)
  echo "+$(el flaps-total) == $FLAPS_CSV && $(el state) == '$state' && $DRAWN" > expect.js.tmp
  mv expect.js.tmp expect.js
}

check_final_page() {
  local dom=$1 state=$2
  if ! probe_step shot 60; then
    python3 -c 'import json, sys, urllib.request; d = json.load(urllib.request.urlopen(sys.argv[1] + "state"));
print("server /state:", d["counts"], "state", (d["status"] or {}).get("state_name"))' "$PAGE" || true
    fail "the page never showed the end of the run ($(cat expect.js)); $(tail -n 2 probe.log)"
  fi
  local total done_ priming last
  total=$(dom_value "$dom" flaps-total) done_=$(dom_value "$dom" flaps-done) priming=$(dom_value "$dom" flaps-priming)
  last=$(dom_value "$dom" last-reward)
  note "page: $total flaps ($priming priming, $done_ after, $(dom_value "$dom" flaps-missed) not heard), last reward $last, state $(dom_value "$dom" state);" \
       "run: $FLAPS_CSV flaps ($LEARN_CSV after priming), trials.csv's last reward $REWARD_CSV"
  [[ $total == "$FLAPS_CSV" ]] || fail "the page shows $total flaps, flaps.csv has $FLAPS_CSV"
  [[ $done_ == "$LEARN_CSV" ]] || fail "the page shows $done_ flaps after priming, flaps.csv has $LEARN_CSV"
  awk -v a="$last" -v b="$REWARD_CSV" 'BEGIN { d = a - b; if (d < 0) d = -d; s = b < 0 ? -b : b; exit !(a != "" && d <= 1e-8 * s) }' ||
    fail "the page's last reward '$last' is not trials.csv's $REWARD_CSV"
  [[ $(dom_value "$dom" state) == "$state" ]] || fail "the page shows state '$(dom_value "$dom" state)', expected $state"
  grep -q 'class="policy"' "$dom" || fail "no policy waveform drawn"
  [[ -s $WORK/monitor.png ]] || fail "no screenshot"
  note "screenshot $WORK/monitor.png ($(stat -c %s "$WORK/monitor.png") bytes)"
}

case_live() {
  sed -e "s/^host_watchdog_s = [0-9.]*/host_watchdog_s = 5.0/" "$ROOT/firmware/config/rig.toml" > rig.toml
  cp "$ROOT/host/config/learn.toml" learn.toml
  # Signed, as a lab runs it (docs/hardening.md): the monitor only listens, it needs no key.
  "$HEAVE" keygen --out key > keygen.log 2>&1 || fail "heave keygen: $(cat keygen.log)"
  "$SIM" --bus "$BUS" --seed 3 > sim.log 2>&1 &
  PIDS[sim]=$!
  wait_for "grep -qs serving sim.log" 10 || fail "heave-sim did not start"
  "$RIG" --config rig.toml --bus "$BUS" --lcm-url "$URL" --clock lockstep --wait-policy --raw --no-mlock \
    --key-file key > rig.log 2>&1 &
  PIDS[rig]=$!
  wait_for "grep -qs 'clock lockstep' rig.log" 10 || fail "heave-rig did not start"
  start_monitor --lcm-url "$URL" --config learn.toml --flaps "$LEARN_FLAPS"
  "$HEAVE" learn --config learn.toml --lcm-url "$URL" --out run --flaps "$LEARN_FLAPS" \
    --key-file key > learn.log 2>&1 &
  PIDS[learn]=$!
  local t0=$SECONDS
  start_probe "wait:+$(el flaps-total) >= $MIN_LIVE_FLAPS && $DRAWN" dump:live.html waitfile:expect.js dump:final.html \
    shot:monitor.png
  probe_step dump 150 || fail "the page did not show $MIN_LIVE_FLAPS flaps: $(tail -n 2 probe.log)"
  kill -0 "${PIDS[learn]}" 2>/dev/null || fail "heave learn had ended before the page showed $MIN_LIVE_FLAPS flaps"
  local live_state
  live_state=$(dom_value live.html state)
  note "the page showed $(dom_value live.html flaps-total) flaps $((SECONDS - t0)) s after heave learn started," \
       "state $live_state, while heave learn ran"
  [[ $live_state == RUNNING ]] || fail "mid-run the page shows state '$live_state', expected RUNNING"
  grep -q 'class="measured"' live.html || fail "no measured z from HEAVE_RAW drawn"
  wait "${PIDS[learn]}" || fail "heave learn failed"
  unset "PIDS[learn]"
  expect_end_of_run run READY  # the rig's STOP: RUNNING -> STOPPING -> READY
  check_final_page final.html READY
}

case_replay() {
  "$HEAVE" demo --flaps "$LEARN_FLAPS" --no-plot --out run > demo.log 2>&1 || fail "heave demo failed"
  start_monitor --run run
  expect_end_of_run run READY
  start_probe waitfile:expect.js dump:final.html shot:monitor.png
  check_final_page final.html READY
}

case $CASE in
  live) case_live ;;
  replay) case_replay ;;
  *) echo "unknown case '$CASE' (expected live or replay)" >&2; exit 2 ;;
esac
kill -TERM "${PIDS[monitor]}"
wait "${PIDS[monitor]}" || fail "heave monitor exited $? on SIGTERM"
unset "PIDS[monitor]"
wait "${PIDS[probe]}" || fail "page_probe failed"
unset "PIDS[probe]"
note "$(tail -n 1 monitor.log)"
note "PASS"
