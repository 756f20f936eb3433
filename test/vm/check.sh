#!/usr/bin/env bash
# The host side of the VM test (scripts/vm-test.sh): asserts what test/vm/guest.sh recorded inside
# the VM (results.txt, the run directories, candump.log) and prints the figures the run is judged by.
#   check.sh OUT_DIR BUILD_DIR FLAVOUR MODE WALL_S   (MODE full | soak: test/vm/guest.sh)
# Exit 0 pass, 1 fail.
set -euo pipefail
OUT=$1 BUILD=$2 FLAVOUR=$3 MODE=$4 WALL_S=$5
R=$OUT/results.txt
failures=0

fail() {
  echo "FAIL ($FLAVOUR): $*" >&2
  failures=$((failures + 1))
}
# expect REGEX WHAT: one line of results.txt must match
expect() { grep -Eq "$1" "$R" || fail "$2 (no line matching '$1')"; }
field() { sed -n "s/^$1 //p" "$R" | tail -n 1; }

if [[ ! -s $R ]]; then
  tail -n 60 "$OUT/console.log" >&2
  echo "FAIL ($FLAVOUR): the guest wrote no results (console above)" >&2
  exit 1
fi
grep -q "^VM: guest exited 0" "$OUT/console.log" || fail "the guest script did not finish cleanly"
grep "^VM: insmod .* failed" "$OUT/console.log" >&2 && fail "a kernel module did not load"

expect "^kernel [^ ]*-$FLAVOUR " "the VM ran another kernel than the $FLAVOUR flavour"
[[ $FLAVOUR != rt-amd64 ]] || expect "^kernel .* PREEMPT_RT" "the rt kernel is not PREEMPT_RT"
for m in can can_raw can_dev vcan; do expect "^module $m loaded" "module $m"; done
expect "^unprivileged_send ok" "a raw CAN socket was refused to an unprivileged user"
expect "^vcan0 mtu 16$" "vcan0 is not a classic-CAN (mtu 16) interface"
expect "^filter exit 0 " "the backend's filters let a foreign frame through or dropped a rig id (filter.log)"
if [[ $MODE == full ]]; then
  grep "^learn.toml: " "$R" >&2 && fail "the VM's learn.toml could not be derived from host/config/learn.toml"
  expect "^learn exit 0 " "heave learn over socketcan:vcan0 failed (learn.log)"
  grep -q "interrupted (Ctrl-C or SIGTERM)" "$OUT/learn.log" || fail "heave learn did not end on the test's SIGTERM"
  expect "^check_run exit 0" "the run directory check failed (check_run.log)"
  expect "^watch_down exit 0 held FAULT fault 5 " "vcan0 down: the rig did not fault with SENSOR_TIMEOUT"
  expect "^watch_down .*torque -?0\.000 N m" "vcan0 down: the drive was not disabled (torque not zero)"
  expect "^learn_fault_clears [1-9]" "vcan0 back up: heave learn did not clear the fault"
  expect "^watch_up exit 0 held CENTERING fault 0 " "vcan0 back up: the rig did not leave FAULT for CENTERING"
  expect "^watch_busoff exit 0 held FAULT fault 10 " "a bus-off error frame did not fault the rig with CAN_BUS_OFF"
  expect "^rig exit 0 .*drive disabled" "heave-rig did not stop with its drive disabled"
  expect "^rig_rx_to_tick receive-to-tick latency .* over [1-9][0-9]* ticks" \
    "heave-rig measured no receive-to-tick latency from SO_TIMESTAMP"
fi
expect "^sim exit 0" "heave-sim did not stop cleanly"
expect "^soak exit 0" "the realtime jitter soak failed (soak.err)"
expect "^monitor exit 0" "frame sizes or SO_TIMESTAMP wrong (monitor.log)"
expect "^monitor: kernel sizes: [1-9][0-9]* frames of CAN_MTU \(16 bytes\), 0 of another size" "a frame of another size than CAN_MTU"
expect "^monitor: backend frames [1-9][0-9]*, malformed 0; SO_TIMESTAMP on [1-9][0-9]*, without 0" "a frame without SO_TIMESTAMP"

# The candump log against common/heave.dbc with the project's DBC test.
foreign=$(field learn_foreign_injected)
if [[ -s $OUT/candump.log ]]; then
  HEAVE_CANDUMP_LOG=$OUT/candump.log HEAVE_CANDUMP_FOREIGN=${foreign:-0} \
    "$BUILD/test/common/dbc_test" --gtest_filter=Dbc.DecodesACandumpLog > "$OUT/dbc.log" 2>&1 ||
    fail "the candump log does not decode against common/heave.dbc ($OUT/dbc.log)"
  grep -q "\[  PASSED  \] 1 test" "$OUT/dbc.log" || fail "the DBC test did not run on the log"
else
  fail "candump recorded nothing"
fi

echo "== VM test, $FLAVOUR kernel (figures under emulation are indicative only)"
echo "kernel:          $(field kernel)"
echo "accel:           $(sed -n 's/^VM: accel //p' "$OUT/console.log")"
echo "boot:            guest script started at $(field guest_start_s) s of VM uptime; the whole VM run $WALL_S s wall"
if [[ $MODE == full ]]; then
  echo "learning run:    $(field learn) (includes priming)"
  echo "link down:       $(field watch_down)"
  echo "link up:         $(field watch_up); $(field learn_fault_clears) CLEAR_FAULTs sent"
  echo "error frame:     $(field watch_busoff)"
  echo "rig:             $(field rig_lockstep)"
  echo "receive-to-tick: $(field rig_rx_to_tick) (heave-rig, SO_TIMESTAMP of the newest frame to the tick)"
fi
echo "candump:         $(grep '^candump: .* frames, ' "$OUT/dbc.log" 2>/dev/null | sed 's/^candump: //')"
echo "frame sizes:     $(sed -n 's/^monitor: kernel sizes: //p' "$R")"
echo "SO_TIMESTAMP:    $(sed -n 's/^monitor: receive-to-read latency //p' "$R") (kernel receive to userspace read)"
echo "realtime clock:  $(sed -n 's/^soak wake-up latency //p' "$R"); $(sed -n 's/^soak deadline misses: /deadline misses /p' "$R") in $(sed -n 's/^soak jitter soak: //p' "$R")"
if ((failures > 0)); then
  echo "----- console (tail)" >&2
  tail -n 30 "$OUT/console.log" >&2
  echo "FAIL ($FLAVOUR): $failures checks failed; the guest's logs are in $OUT" >&2
  exit 1
fi
echo "PASS ($FLAVOUR)"
