#!/usr/bin/env bash
# heave-deploy end to end without hardware: a throwaway Debian root plays the rig, reached over
# ssh (its own sshd on 127.0.0.1:2222) inside a private network namespace, with heave-sim as its
# CAN devices and LCM confined to that namespace's loopback. Checks: refusal while RUNNING,
# --force, first install, upgrade keeping the previous package, --rollback, and the HEAVE_STATUS
# confirmation with the installed version.
source "$(dirname "$0")/lib.sh"
need_root
[[ -x ${HEAVE:-} ]] || skip "heave (host build) not built: it reads HEAVE_STATUS for the deploy command"
[[ -x ${HEAVE_SIM:-} ]] || skip "heave-sim not built"
if [[ ${HEAVE_DEPLOY_IN_NETNS:-} != 1 ]]; then
  command -v unshare >/dev/null || skip "unshare missing (util-linux)"
  exec unshare --net --mount env HEAVE_DEPLOY_IN_NETNS=1 "$0" "$@"
fi
# From here on: a network namespace of our own (only lo) and a private mount namespace.
ip link set lo up
ip route add 224.0.0.0/4 dev lo
r1=$(deb heave-rig 1); r2=$(deb heave-rig 2)
v1=$(dpkg-deb -f "$r1" Version); v2=$(dpkg-deb -f "$r2" Version)
ROOT=$(new_root)
tmp=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  [[ -f $ROOT/run/heave-rig.pid ]] && kill "$(cat "$ROOT/run/heave-rig.pid")" 2>/dev/null || true
  [[ -f $ROOT/run/sshd.pid ]] && kill "$(cat "$ROOT/run/sshd.pid")" 2>/dev/null || true
  sleep 0.5
  drop_root "$ROOT"; rm -rf "$tmp"
}
trap cleanup EXIT
mount -t proc proc "$ROOT/proc"
mount --bind /dev "$ROOT/dev"
mount -t tmpfs tmpfs "$ROOT/run"
mkdir -p "$ROOT/run/sshd" "$ROOT/root/.ssh"

# The rig's sshd, keys made for this run only.
ssh-keygen -q -t ed25519 -N '' -f "$tmp/id" -C heave-deploy-test
install -m 0600 "$tmp/id.pub" "$ROOT/root/.ssh/authorized_keys"
chroot "$ROOT" ssh-keygen -A >/dev/null
chroot "$ROOT" /usr/sbin/sshd -p 2222 -o ListenAddress=127.0.0.1 -o PidFile=/run/sshd.pid \
  -o PasswordAuthentication=no -o PermitRootLogin=prohibit-password -o UsePAM=no
for _ in $(seq 50); do (exec 3<>/dev/tcp/127.0.0.1/2222) 2>/dev/null && break; sleep 0.1; done

# The rig's CAN devices (abstract unix sockets are per network namespace: the chroot sees them).
bus="unix:@heave-deploy-$$"
"$HEAVE_SIM" --bus "$bus" >"$tmp/sim.log" 2>&1 &
pids+=($!)
url="udpm://239.255.76.67:7667?ttl=0"
printf 'HEAVE_RIG_ARGS="--bus %s --lcm-url %s --no-mlock --key-file /etc/heave/rig.key"\n' "$bus" "$url" >"$tmp/heave-rig.default"

deploy() {
  "$SOURCE_DIR/scripts/deploy.sh" --target root@127.0.0.1 -p 2222 -i "$tmp/id" \
    -o StrictHostKeyChecking=no -o UserKnownHostsFile=/dev/null -o LogLevel=ERROR \
    --heave "$HEAVE" --lcm-url "$url" --status-timeout 15 --host-key "$tmp/host.key" "$@"
}
installed() { chroot "$ROOT" dpkg-query -W -f='${Version}' heave-rig 2>/dev/null || true; }
run_deploy() {  # run_deploy EXPECTED_RC WHAT ARGS...: runs deploy, checks its exit code, keeps output
  local want=$1 what=$2; shift 2
  deploy "$@" >"$tmp/out" 2>&1 && rc=0 || rc=$?
  sed 's/^/     | /' "$tmp/out"
  check "$what (exit $rc, want $want)" test "$rc" -eq "$want"
}

echo "-- a rig reporting RUNNING: refused, then --force"
"$STATUS_PUBLISHER" "$url" 3 "heave-rig-fixture" 60 &
fixture=$!; pids+=($fixture)
sleep 0.3
run_deploy 3 "refuses while the rig reports RUNNING" --package "$r1" --defaults "$tmp/heave-rig.default"
check "refusal names the state" grep -q "refusing: the rig is RUNNING" "$tmp/out"
check "nothing installed after the refusal" test -z "$(installed)"
run_deploy 0 "--force deploys anyway" --package "$r1" --defaults "$tmp/heave-rig.default" --force
check "installed $v1" test "$(installed)" = "$v1"
check "confirmed by the rig's own HEAVE_STATUS, not the fixture's" grep -q "runs heave-rig " "$tmp/out"
check "the rig's key was made at install and runs the link" grep -q "host link authenticated" "$ROOT/var/log/heave-rig.log"
check "the host now holds the rig's key (mode 600)" test "$(stat -c %a "$tmp/host.key" 2>/dev/null)" = 600 -a \
  "$(cat "$tmp/host.key" 2>/dev/null)" = "$(cat "$ROOT/etc/heave/rig.key")"
kill "$fixture" 2>/dev/null || true; wait "$fixture" 2>/dev/null || true
pid=$(cat "$ROOT/run/heave-rig.pid" 2>/dev/null || true)
# The host has no heave-rig account: compare the process's uid with the root's.
rig_uid=$(chroot "$ROOT" getent passwd heave-rig | cut -d: -f3)
check "heave-rig runs as user heave-rig (uid ${rig_uid:-?})" test "$(ps -o uid= -p "${pid:-0}" 2>/dev/null | xargs)" = "${rig_uid:-none}"
"$HEAVE" rig-status --lcm-url "$url" --timeout 3 >"$tmp/status" 2>&1 || true
check "the rig is IDLE" grep -qx state=IDLE "$tmp/status"
grep -qx state=IDLE "$tmp/status" || { sed 's/^/     status | /' "$tmp/status"; tail -20 "$ROOT/var/log/heave-rig.log" | sed 's/^/     rig log | /'; }

echo "-- upgrade to $v2"
run_deploy 0 "deploy $v2" --package "$r2"
check "installed $v2" test "$(installed)" = "$v2"
check "previous package kept on the target" test "$(dpkg-deb -f "$ROOT/var/lib/heave-deploy/previous.deb" Version)" = "$v1"
check "the defaults given at first deploy survive the upgrade" grep -q "$bus" "$ROOT/etc/default/heave-rig"
newpid=$(cat "$ROOT/run/heave-rig.pid" 2>/dev/null || true)
check "heave-rig was restarted (new pid)" test -n "$newpid" -a "$newpid" != "$pid"
check "the old heave-rig exited after its safe stop" grep -q "stopped after .* drive disabled" "$ROOT/var/log/heave-rig.log"

echo "-- rollback"
run_deploy 0 "--rollback" --rollback
check "rolled back to $v1" test "$(installed)" = "$v1"
check "the rolled-back package is now the previous one" test "$(dpkg-deb -f "$ROOT/var/lib/heave-deploy/previous.deb" Version)" = "$v2"

echo "-- bad input"
run_deploy 2 "unknown --arch is refused" --package "$r2" --arch sparc
check "error names the accepted values" grep -q "expected aarch64, i686 or x86_64" "$tmp/out"
run_deploy 2 "missing --package file is refused" --package /nonexistent.deb
finish
