#!/usr/bin/env bash
# What heave monitor costs heave learn (docs/monitor.md §7): the same lockstep run (heave-sim seed 3,
# heave-rig --wait-policy --raw, the shipped learn.toml) in a private network namespace, alternately
# without and with `heave learn --monitor` and a headless Chromium holding the page open, ROUNDS
# times each; prints flaps per wall second of every run. Run by hand, not by ctest (minutes).
#   monitor_load.sh HEAVE_SIM HEAVE_RIG HEAVE WORK_DIR [FLAPS=200] [ROUNDS=3]
# RAW=0 runs the rig without --raw (no HEAVE_RAW flood on the multicast group).
set -euo pipefail
if [[ -z ${HEAVE_E2E_NETNS:-} ]]; then
  HEAVE_E2E_NETNS=1 exec unshare -n "$0" "$@"
fi
ip link set lo up && ip route add 224.0.0.0/4 dev lo
SIM=$(realpath "$1") RIG=$(realpath "$2") HEAVE=$(realpath "$3") WORK=$4 FLAPS=${5:-200} ROUNDS=${6:-3}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
URL="udpm://239.255.76.67:7667?ttl=0"
CHROMIUM=$(command -v chromium)
TIMER=""  # heave learn's own CPU time too, where GNU time is installed
[[ -x /usr/bin/time ]] && TIMER="/usr/bin/time -f %U+%S -o $WORK/cpu"
RAW_FLAG=--raw
[[ ${RAW:-1} == 0 ]] && RAW_FLAG=
rm -rf "$WORK" && mkdir -p "$WORK" && cd "$WORK"
sed -e "s/^host_watchdog_s = [0-9.]*/host_watchdog_s = 5.0/" "$ROOT/firmware/config/rig.toml" > rig.toml
"$HEAVE" keygen --out key > /dev/null  # signed, as the lab runs (docs/hardening.md)
pids=()
trap 'for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done' EXIT

one_run() {  # $1: plain | monitor
  local mode=$1 n=$2 bus="unix:@heave-load-$$-$2"
  "$SIM" --bus "$bus" --seed 3 > "sim$n.log" 2>&1 & local sim=$!
  pids+=("$sim")
  until grep -qs serving "sim$n.log"; do sleep 0.1; done
  "$RIG" --config rig.toml --bus "$bus" --lcm-url "$URL" --clock lockstep --wait-policy $RAW_FLAG --no-mlock \
    --key-file key > "rig$n.log" 2>&1 & local rig=$!
  pids+=("$rig")
  until grep -qs 'clock lockstep' "rig$n.log"; do sleep 0.1; done
  local extra=() chrome=""
  [[ $mode == monitor ]] && extra=(--monitor 127.0.0.1:0)
  local t0 t1
  t0=$(date +%s.%N)
  $TIMER "$HEAVE" learn --config "$ROOT/host/config/learn.toml" --lcm-url "$URL" --out "run$n" --flaps "$FLAPS" \
    --key-file key "${extra[@]}" > "learn$n.log" 2>&1 & local learn=$!
  if [[ $mode == monitor ]]; then
    until grep -qs 'monitor on http' "learn$n.log"; do sleep 0.05; done
    local page
    page=$(sed -n 's/.*monitor on \(http:[^ ]*\).*/\1/p' "learn$n.log")
    "$CHROMIUM" --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --user-data-dir="$WORK/profile$n" \
      --remote-debugging-port=0 "$page" > "chrome$n.log" 2>&1 & chrome=$!
    pids+=("$chrome")
  fi
  local rc=0
  wait "$learn" || rc=$?
  t1=$(date +%s.%N)
  [[ -n $chrome ]] && kill -TERM "$chrome" && wait "$chrome" 2>/dev/null || true
  kill -TERM "$rig" "$sim"; wait "$rig" "$sim" || true
  local flaps cpu=""
  flaps=$(($(wc -l < "run$n/flaps.csv") - 1))
  [[ -f $WORK/cpu ]] && cpu=$(tail -n 1 "$WORK/cpu" | bc -l) && rm -f "$WORK/cpu"
  awk -v m="$mode" -v f="$flaps" -v a="$t0" -v b="$t1" \
    -v rc="$rc" -v cpu="$cpu" 'BEGIN { printf "%-8s %4d flaps in %6.2f s wall: %6.2f flaps/s, heave learn CPU %s s%s\n",
      m, f, b - a, f / (b - a), cpu == "" ? "?" : cpu, rc == 0 ? "" : "  (heave learn FAILED: " rc ")" }'
}

n=0
for ((r = 0; r < ROUNDS; ++r)); do
  for mode in plain monitor; do
    n=$((n + 1))
    one_run "$mode" "$n"
  done
done
