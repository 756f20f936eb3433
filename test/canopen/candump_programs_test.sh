#!/usr/bin/env bash
# heave-sim and heave-rig (lockstep) over the emulated bus unix:@NAME, each with --candump FILE, for
# one simulated second; then check_candump.py reads both logs with python3-can's CanutilsLogReader
# (can-utils' candump -l format) and checks the frames and their timestamps (docs/can.md,
# "CANopen library"). LCM stays in the rig's process (memq://): no network is used.
#   candump_programs_test.sh HEAVE_SIM HEAVE_RIG WORK_DIR SOURCE_DIR
# Exit 0 pass, 1 fail.
set -euo pipefail
[[ $# -eq 4 ]] || { echo "usage: $0 HEAVE_SIM HEAVE_RIG WORK_DIR SOURCE_DIR" >&2; exit 2; }
SIM=$1 RIG=$2 WORK=$3 SRC=$4
SIM_SECONDS=1
NAME="heave-cd-$$"
rm -rf "$WORK"
mkdir -p "$WORK"
cd "$WORK"
sim_pid="" rig_pid=""
cleanup() {
  [[ -n $sim_pid ]] && kill -KILL "$sim_pid" 2>/dev/null || true
  [[ -n $rig_pid ]] && kill -KILL "$rig_pid" 2>/dev/null || true
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  for f in sim.err rig.err; do echo "----- $f" >&2; tail -n 15 "$f" >&2 || true; done
  exit 1
}

# A log that cannot be written is a usage error (exit 2) naming the flag and the file, before anything runs.
bad_log() {  # program args...: expects exit 2 naming --candump and the file
  local rc=0
  "$@" --candump /nonexistent/dir/x.log >bad.out 2>&1 || rc=$?
  [[ $rc -eq 2 ]] && grep -q -- "--candump" bad.out && grep -q "/nonexistent/dir/x.log" bad.out ||
    fail "$(basename "$1") --candump into a missing directory: exit $rc, not 2 naming the flag and file: $(cat bad.out)"
}
bad_log "$SIM" --bus "unix:@$NAME-bad"
bad_log "$RIG" --bus "unix:@$NAME-bad" --allow-unsigned --no-mlock --lcm-url memq://

start_us=$(date +%s%6N)
"$SIM" --bus "unix:@$NAME" --duration "$SIM_SECONDS" --candump sim.log >sim.out 2>sim.err &
sim_pid=$!
for _ in $(seq 50); do grep -q serving sim.out 2>/dev/null && break; sleep 0.1; done
grep -q serving sim.out || fail "heave-sim did not start"
"$RIG" --bus "unix:@$NAME" --clock lockstep --allow-unsigned --no-mlock --lcm-url memq:// --candump rig.log \
  >rig.out 2>rig.err &
rig_pid=$!
wait "$sim_pid" || fail "heave-sim exited $?"
sim_pid=""
kill -INT "$rig_pid"  # the sim is gone: stop the rig (it disables the drive and exits)
rc=0
wait "$rig_pid" || rc=$?
rig_pid=""
# The rig may see the devices vanish before SIGINT (a sensor timeout): stopped either way, exit 0 or 1.
[[ $rc -le 1 ]] || fail "heave-rig exited $rc"
grep -q "candump: .* 0 dropped" rig.err || fail "heave-rig's candump dropped frames or was not written"
end_us=$(date +%s%6N)
syncs=$(sed -n 's/^heave-sim: \([0-9]*\) SYNCs.*/\1/p' sim.err)
[[ -n $syncs ]] || fail "heave-sim printed no SYNC count"
/usr/bin/python3 "$SRC/check_candump.py" --sim sim.log --rig rig.log --channel "$NAME" --sim-syncs "$syncs" \
  --start-us "$start_us" --end-us "$end_us" || fail "the candump logs do not check out"
# The rig's boot, frame by frame, against CiA 301/402's order (docs/can.md, "Boot sequence").
/usr/bin/python3 "$SRC/check_boot_order.py" rig.log || fail "heave-rig's boot is out of order"
echo "PASS: $syncs SYNCs, $(wc -l <sim.log) frames in sim.log, $(wc -l <rig.log) in rig.log"
