#!/usr/bin/env bash
# Runs inside the VM (scripts/vm-test.sh; test/vm/init.sh chroots into the host's / and starts it):
# the kernel's CAN stack on vcan0 with heave-sim, heave-rig and heave learn as three processes, as on
# a rig (docs/heave-rig.md, "Running on a real CAN interface"). LCM stays inside the VM (it has no
# network device; lo carries the multicast), so nothing is forwarded and the host never joins.
# Every result is a "key value..." line in $HEAVE_OUT/results.txt; test/vm/check.sh asserts them on
# the host. Each step has its own timeout, and a failed step is recorded and the rest still run.
#   env: HEAVE_OUT (writable share), HEAVE_BUILD (build tree), HEAVE_FLAPS (learnt flaps before the
#        link goes down),
#        HEAVE_MODE full (everything below) | soak (interface, filters, devices and the realtime soak:
#        the PREEMPT_RT kernel's run, which is about its clock)
set -uo pipefail

readonly STEP_TIMEOUT_S=420   # the learning run under emulation (centring, priming, the link's fault)
readonly SOAK_S=5             # realtime clock's jitter soak [s]
readonly URL="udpm://239.255.76.67:7667?ttl=0"
readonly BUS=socketcan:vcan0
SRC=$(cd "$(dirname "$0")/../.." && pwd)
B=$HEAVE_BUILD OUT=$HEAVE_OUT FLAPS=$HEAVE_FLAPS MODE=${HEAVE_MODE:-full}
SIM=$B/sim/heave-sim RIG=$B/firmware/heave-rig HEAVE=$B/host/heave
PROBE=$B/test/e2e/heave_e2e_probe CANPROBE=$B/test/vm/vm_can_probe
KEY=/run/heave/heave.key  # the host link is signed, as on a rig (docs/hardening.md); tmpfs keeps mode 600
declare -A PIDS=()

uptime_s() { cut -d' ' -f1 /proc/uptime; }
result() { echo "$*" >> "$OUT/results.txt"; echo "VM: $*"; }
wait_for() {  # wait_for COMMAND TIMEOUT_S
  local t=0
  until eval "$1"; do
    sleep 0.2
    t=$((t + 1))
    ((t <= $2 * 5)) || return 1
  done
}
# stop NAME [SIGNAL]: signals it and waits (10 s, then SIGKILL); EXIT_CODE is its exit code.
stop() {
  local pid=${PIDS[$1]}
  kill -"${2:-TERM}" "$pid" 2>/dev/null
  wait_for "! kill -0 $pid 2>/dev/null" 30 || kill -KILL "$pid" 2>/dev/null
  wait "$pid"
  EXIT_CODE=$?
  unset "PIDS[$1]"
}
cleanup() { for n in "${!PIDS[@]}"; do kill -KILL "${PIDS[$n]}" 2>/dev/null; done; }
trap cleanup EXIT

cd "$OUT" || exit 1
result "guest_start_s $(uptime_s)"
result "mode $MODE"
result "kernel $(uname -r) $(uname -v | grep -o PREEMPT_RT || echo PREEMPT_DYNAMIC)"

# --- the interface, as on a rig with the modules loaded (the initramfs loaded them from this kernel)
for m in can can_raw can_dev vcan; do
  grep -q "^$m " /proc/modules && result "module $m loaded" || result "module $m MISSING"
done
ip link add dev vcan0 type vcan && ip link set vcan0 mtu 16 && ip link set up vcan0 ||
  result "vcan0 could not be created"
result "vcan0 $(ip -details link show vcan0 | head -n 1 | grep -o 'mtu [0-9]*')"
setpriv --reuid=65534 --regid=65534 --clear-groups cansend vcan0 7FF#00 &&
  result "unprivileged_send ok" || result "unprivileged_send refused"
ip link set lo up && ip route add 224.0.0.0/4 dev lo || result "lo multicast route failed"

# The shipped learn.toml with a shorter priming (every bring-up primes, and this run brings the rig
# up twice: at the start and after the link's fault), more fault clears and longer timeouts: under
# emulation a flap takes 5 to 15 s of wall time, centring up to minutes, and the rig's answer to
# CLEAR_FAULT seconds.
learn_config() {
  sed -e '/^\[priming\]/,/^\[/ s/^max_flaps = [0-9]*/max_flaps = 6/' -e 's/^min_flaps = [0-9]*/min_flaps = 4/' \
      -e 's/^window_flaps = [0-9]*/window_flaps = 2/' -e 's/^max_fault_clears = [0-9]*/max_fault_clears = 20/' \
      -e 's/^trial_timeout_s = [0-9.]*/trial_timeout_s = 120.0/' -e 's/^rig_timeout_s = [0-9.]*/rig_timeout_s = 30.0/' \
      -e 's/^center_timeout_s = [0-9.]*/center_timeout_s = 300.0/' \
      "$SRC/host/config/learn.toml" > learn.toml
  local n
  n=$(grep -cE "^(max_fault_clears = 20|min_flaps = 4|window_flaps = 2|max_flaps = 6|trial_timeout_s = 120.0|rig_timeout_s = 30.0|center_timeout_s = 300.0) " learn.toml)
  ((n == 7)) || result "learn.toml: only $n of 7 keys edited"
}
# candump exits when the interface goes down ("read: Network is down"): one log per stretch of link.
start_candump() {
  (cd candump && exec candump -l vcan0) >> candump.err 2>&1 &
  PIDS[candump]=$!
  sleep 1.1  # its log file is named by the second it starts
}
budget_flaps() { [[ -f run/flaps.csv ]] && awk -F, 'NR > 1 && $13 != "priming"' run/flaps.csv | wc -l || echo 0; }

# A short learning run over the kernel's bus, with foreign frames injected all along; after
# HEAVE_FLAPS learnt flaps vcan0 goes down (the devices fall silent: the rig faults with
# SENSOR_TIMEOUT and disables the drive) and comes back up (heave learn clears the fault and the rig
# centres again); then heave learn is stopped (SIGTERM) rather than primed and run on, which would
# add minutes of emulated time and show nothing new.
learning_phase() {
  learn_config
  "$RIG" --config "$SRC/firmware/config/rig.toml" --bus "$BUS" --lcm-url "$URL" --clock lockstep --wait-policy \
    "${AUTH[@]}" --no-mlock > rig.log 2>&1 &
  PIDS[rig]=$!
  wait_for "grep -qs 'clock lockstep' rig.log" 60 || result "heave-rig did not start"
  local t0 rc foreign=0 downed=0
  t0=$(uptime_s)
  timeout $STEP_TIMEOUT_S "$HEAVE" learn --config learn.toml --lcm-url "$URL" --out run --flaps 1000 \
    "${AUTH[@]}" > learn.log 2>&1 &
  PIDS[learn]=$!
  while kill -0 "${PIDS[learn]}" 2>/dev/null; do
    sleep 1
    cansend vcan0 123#DEADBEEF && cansend vcan0 1F000204#00 && cansend vcan0 204#R && foreign=$((foreign + 3))
    if ((downed == 0 && $(budget_flaps) >= FLAPS)); then
      link_down_and_up
      downed=1
    fi
  done
  wait "${PIDS[learn]}"
  rc=$?
  unset "PIDS[learn]"
  result "learn exit $rc wall_s $(awk -v a="$t0" -v b="$(uptime_s)" 'BEGIN { printf "%.1f", b - a }')" \
    "flaps $(($(wc -l < run/flaps.csv) - 1)) budget $(budget_flaps)"
  result "learn_foreign_injected $foreign"
  result "learn_fault_clears $(grep -c 'clearing fault 5' run/session.log)"
  "$PROBE" check-run run --min-flaps "$FLAPS" > check_run.log 2>&1
  result "check_run exit $?"
}

link_down_and_up() {
  "$PROBE" watch --lcm-url "$URL" --state FAULT --fault 5 --hold 0.5 --timeout 60 > watch_down.log 2>&1 &
  PIDS[watch]=$!
  wait_for "grep -qs watching: watch_down.log" 30
  ip link set vcan0 down
  result "link_down_at_s $(uptime_s)"
  wait "${PIDS[watch]}"
  result "watch_down exit $? $(grep '^held' watch_down.log)"
  unset "PIDS[watch]"
  stop candump  # exited by itself when the link went down
  "$PROBE" watch --lcm-url "$URL" --state CENTERING --fault 0 --hold 0.2 --timeout 90 > watch_up.log 2>&1 &
  PIDS[watch]=$!
  wait_for "grep -qs watching: watch_up.log" 30
  ip link set vcan0 up
  result "link_up_at_s $(uptime_s)"
  start_candump
  wait "${PIDS[watch]}"
  result "watch_up exit $? $(grep '^held' watch_up.log)"
  unset "PIDS[watch]"
  kill -TERM "${PIDS[learn]}"
}

# An error frame (bus-off, as a controller reports it; vcan makes none itself) is CAN_BUS_OFF at once.
busoff_phase() {
  "$PROBE" watch --lcm-url "$URL" --state FAULT --fault 10 --hold 1 --timeout 60 > watch_busoff.log 2>&1 &
  PIDS[watch]=$!
  wait_for "grep -qs watching: watch_busoff.log" 30
  cansend vcan0 20000040#0000000000000000
  wait "${PIDS[watch]}"
  result "watch_busoff exit $? $(grep '^held' watch_busoff.log)"
  unset "PIDS[watch]"
  stop rig
  result "rig exit $EXIT_CODE $(grep 'stopped after' rig.log)"
  result "rig_lockstep $(grep 'lockstep step' rig.log | sed 's/heave-rig: //')"
  result "rig_rx_to_tick $(grep 'receive-to-tick' rig.log | sed 's/heave-rig: //')"
}

"$HEAVE" keygen --out "$KEY" > keygen.log 2>&1 || result "heave keygen failed"
AUTH=(--key-file "$KEY")

# --- filters: foreign frames (other ids, extended, RTR) never reach the backend; the rig's ids do
"$CANPROBE" filter --bus "$BUS" --expect 0x701,0x181 --timeout 30 > filter.log 2>&1 &
PIDS[filter]=$!
wait_for "grep -qs listening filter.log" 30
for f in 123#11 7FF#22 12345678#33 181#R 088#44 100#55 17F#66 208#77 6FF#88 1F000181#99; do cansend vcan0 "$f"; done
cansend vcan0 701#05
cansend vcan0 181#0102030405060000
wait "${PIDS[filter]}"
result "filter exit $? foreign_sent 10"
unset "PIDS[filter]"

# --- the traffic of the whole run, as candump records it
mkdir -p candump
start_candump
"$CANPROBE" monitor --bus "$BUS" --duration 1800 > monitor.log 2>&1 &
PIDS[monitor]=$!
wait_for "grep -qs listening monitor.log" 30

"$SIM" --bus "$BUS" --seed 3 > sim.log 2>&1 &
PIDS[sim]=$!
wait_for "grep -qs serving sim.log" 60 || result "heave-sim did not start"
if [[ $MODE == full ]]; then
  learning_phase
  busoff_phase
fi

# --- the realtime clock on this kernel: the loop against the devices, SCHED_FIFO 49, memory locked
timeout 60 "$RIG" --bus "$BUS" --jitter-soak $SOAK_S --rt-priority 49 --lcm-url "$URL" "${AUTH[@]}" > soak.log 2> soak.err
result "soak exit $?"
while read -r line; do result "soak $line"; done < <(grep -E "latency|compute|misses|ticks" soak.log)

stop sim
result "sim exit $EXIT_CODE"
stop monitor
result "monitor exit $EXIT_CODE"
while read -r line; do result "$line"; done < monitor.log
stop candump
cat candump/candump-*.log > candump.log 2>/dev/null
result "candump frames $(wc -l < candump.log 2>/dev/null || echo 0) in $(ls candump | wc -l) logs"
result "guest_end_s $(uptime_s)"
