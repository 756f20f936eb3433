#!/usr/bin/env bash
# Simulated-time ratios side by side in one run (docs/benchmarks.md, "Speed"), and heave-rig's
# resident memory:
#   1. in-process: `heave demo` (plant + emulated CAN devices + firmware core + learner, one
#      thread, lockstep), 1000 flaps; ratio = simulated s / wall s
#   2. multi-process lockstep: (a) heave-sim + heave-rig alone (rig READY), the bus round trip of
#      every tick; (b) heave-sim (bus hub) + heave-rig --clock lockstep --wait-policy + heave learn
#      over LCM udpm ttl=0, 1000 flaps (goal: 100x, i.e. 1000 flaps in 10 s); both inside a private
#      network namespace (lo up, 224.0.0.0/4 routed over it): no packet leaves the machine
#   3. heave-rig's VmRSS / VmHWM sampled through run 2b
#
#   bench/learn/speed_ratios.sh BUILD_DIR [FLAPS]
set -euo pipefail
BUILD=$(cd "$1" && pwd) FLAPS=${2:-1000}
SRC=$(cd "$(dirname "$0")/../.." && pwd)
HEAVE=$BUILD/host/heave SIM=$BUILD/sim/heave-sim RIG=$BUILD/firmware/heave-rig
for b in "$HEAVE" "$SIM" "$RIG"; do [[ -x $b ]] || { echo "missing $b: build heave, heave-sim, heave-rig" >&2; exit 2; }; done

if [[ -z ${HEAVE_BENCH_NETNS:-} ]]; then
  for ns in "-n" "-rn"; do
    if unshare $ns true 2>/dev/null; then HEAVE_BENCH_NETNS=1 exec unshare $ns "$0" "$@"; fi
  done
  echo "cannot create a private network namespace (unshare -n / -rn): LCM multicast must not use real interfaces" >&2
  exit 77
fi
ip link set lo up
ip route add 224.0.0.0/4 dev lo

WORK=${HEAVE_BENCH_WORK:-$(mktemp -d)}  # set HEAVE_BENCH_WORK to keep the logs
mkdir -p "$WORK"
PIDS=()
cleanup() {
  for p in "${PIDS[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  [[ -n ${HEAVE_BENCH_WORK:-} ]] || rm -rf "$WORK"
}
trap cleanup EXIT
cd "$WORK"

URL="udpm://239.255.76.67:7667?ttl=0"

# 1. In-process.
"$HEAVE" demo --flaps "$FLAPS" --seed 1 --out demo --no-plot --json > demo.json 2> demo.err
read -r sim_s wall_s < <(/usr/bin/python3 -c 'import json,sys; d=json.load(open("demo.json")); print(d["sim_time_s"], d["wall_time_s"])')
inproc=$(awk -v s="$sim_s" -v w="$wall_s" 'BEGIN { printf "%.0f", s / w }')

# 2a. Two processes, no learner: heave-sim + heave-rig in lockstep over the emulated bus, the rig
#     holding READY (no policy), until heave-sim has simulated as many seconds as the learning run
#     will: the tick round trip alone.
BUS0="unix:@heave-bench-tick-$$"
"$SIM" --bus "$BUS0" --seed 1 --duration "$FLAPS" > sim0.log 2>&1 &
SIM0_PID=$!
PIDS+=($SIM0_PID)
for _ in $(seq 100); do grep -q serving sim0.log && break; sleep 0.1; done
t0=$(date +%s.%N)
"$RIG" --config "$SRC/firmware/config/rig.toml" --bus "$BUS0" --lcm-url "$URL" --clock lockstep --no-mlock \
  > rig0.log 2>&1 &
RIG0_PID=$!
PIDS+=($RIG0_PID)
wait "$SIM0_PID" || true
t1=$(date +%s.%N)
kill -TERM "$RIG0_PID" 2>/dev/null || true
wait "$RIG0_PID" 2>/dev/null || true
tick_s=$(awk '/ s simulated/ { for (i = 1; i <= NF; ++i) if ($i == "s" && $(i+1) == "simulated") print $(i-1) }' sim0.log)
tick_wall=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }')
tick_ratio=$(awk -v s="$tick_s" -v w="$tick_wall" 'BEGIN { printf "%.0f", s / w }')

# 2b. Three processes over LCM and the emulated bus.
BUS="unix:@heave-bench-$$"
"$SIM" --bus "$BUS" --seed 1 > sim.log 2>&1 &
PIDS+=($!)
for _ in $(seq 100); do grep -q serving sim.log && break; sleep 0.1; done
"$RIG" --config "$SRC/firmware/config/rig.toml" --bus "$BUS" --lcm-url "$URL" --clock lockstep --wait-policy --no-mlock \
  > rig.log 2>&1 &
RIG_PID=$!
PIDS+=($RIG_PID)
for _ in $(seq 100); do grep -q 'clock lockstep' rig.log && break; sleep 0.1; done
t0=$(date +%s.%N)
"$HEAVE" learn --config "$SRC/host/config/learn.toml" --lcm-url "$URL" --out run --flaps "$FLAPS" --quiet > learn.log 2>&1 &
LEARN_PID=$!
PIDS+=($LEARN_PID)
rss_max=0
while kill -0 "$LEARN_PID" 2>/dev/null; do
  rss=$(awk '/^VmRSS/ { print $2 }' /proc/$RIG_PID/status 2>/dev/null || echo 0)
  ((rss > rss_max)) && rss_max=$rss
  sleep 0.2
done
wait "$LEARN_PID" || { echo "heave learn failed:" >&2; tail -20 learn.log >&2; exit 1; }
t1=$(date +%s.%N)
hwm=$(awk '/^VmHWM/ { print $2 }' /proc/$RIG_PID/status)
period=$(awk -F'=' '/^period_s/ { gsub(/[ #].*/, "", $2); print $2; exit }' "$SRC/host/config/learn.toml" 2>/dev/null || true)
period=${period:-1.0}
flaps_done=$(($(wc -l < run/flaps.csv) - 1))
kill -TERM "$RIG_PID" $(jobs -p) 2>/dev/null || true
wait 2>/dev/null || true
multi=$(awk -v f="$flaps_done" -v p="$period" -v a="$t0" -v b="$t1" 'BEGIN { printf "%.0f", f * p / (b - a) }')
multi_wall=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }')

printf '%-44s %10s %10s %8s\n' "configuration" "sim s" "wall s" "ratio"
printf '%-44s %10.0f %10.2f %7sx\n' "in-process (heave demo, $FLAPS flaps)" "$sim_s" "$wall_s" "$inproc"
printf '%-44s %10.0f %10s %7sx\n' "2 processes, emulated bus only (rig READY)" "$tick_s" "$tick_wall" "$tick_ratio"
printf '%-44s %10.0f %10s %7sx   (goal 100x: 1000 flaps in 10 s)\n' \
  "3 processes, LCM + emulated bus ($flaps_done flaps)" "$(awk -v f="$flaps_done" -v p="$period" 'BEGIN{print f*p}')" \
  "$multi_wall" "$multi"
printf 'heave-rig resident memory: VmRSS max %d KiB, VmHWM %d KiB (no mlockall in this run)\n' "$rss_max" "$hwm"
