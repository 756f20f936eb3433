# shellcheck shell=bash disable=SC2016  # wait_for evaluates its single-quoted condition later
# The link cases of three_process_test.sh (sourced by it: its helpers, PIDS, URL, KEY and PROBE are
# in scope). docs/faults.md lists them: an interrupt of heave learn, a forged sender against an
# unsigned and a signed rig, and a run directory whose disk fills up.

# Flaps logged in run directory $1 (priming's included).
flaps_in() { [[ -f $1/flaps.csv ]] && echo $(($(wc -l < "$1/flaps.csv") - 1)) || echo 0; }

# The rig took heave learn's STOP: it holds $1 with no fault code (a dead host would leave it to the
# host watchdog, code 16, 5 s later).
rig_holds_without_fault() {
  "$PROBE" watch --lcm-url "$URL" --state "$1" --fault 0 --hold 0.5 --timeout 15 > watch.log 2>&1 ||
    fail "the rig does not hold $1 without a fault: $(tail -n 2 watch.log)"
}

# SIGINT to heave learn in $1's phase: a clean stop, exit 0 (the README's success: the stop was
# asked for), the run's end in session.log, and a last line saying what happened.
interrupt_learn() {
  local dir=$1
  kill -INT "${PIDS[learn]}"
  wait_exit learn 30
  ((EXIT_CODE == 0)) || fail "heave learn exited $EXIT_CODE on SIGINT (expected 0): $(tail -n 2 learn.log)"
  local last
  last=$(tail -n 1 learn.log)
  [[ $last == "heave learn: finished: interrupted"*"the rig was stopped and the run saved"* ]] ||
    fail "heave learn's last line does not say it was interrupted and stopped cleanly: '$last'"
  grep -q "phase done" "$dir/session.log" || fail "session.log does not record the end of the run"
  ! grep -q "did not confirm the stop" "$dir/session.log" || fail "the rig did not confirm the STOP"
}

# rig.toml for a realtime rig on this shared machine: a stall of the two processes under load must
# not pass for a dead device (lost samples and heartbeats tolerated for 1 s and 5 s).
rig_config_realtime() {
  rig_config "$1"
  sed -i -e 's/^lost_samples_limit = [0-9]*/lost_samples_limit = 1000/' \
         -e 's/^heartbeat_timeout_s = [0-9.]*/heartbeat_timeout_s = 5.0/' rig.toml
  grep -q '^lost_samples_limit = 1000 ' rig.toml || fail "could not set lost_samples_limit in rig.toml"
}

case_interrupt() {
  # 1. While the rig centres on its realtime clock: LCM's wait is where SIGINT lands.
  rig_config_realtime 5.0
  start_sim
  start_rig --clock realtime
  start_learn 100 --out run_centering
  wait_for "grep -qs 'phase centering' run_centering/session.log" 30 || fail "heave learn never sent CENTER"
  sleep 0.5
  interrupt_learn run_centering
  rig_holds_without_fault IDLE
  note "interrupted while centring: $(tail -n 1 learn.log)"
  shutdown_rig_and_sim
  # 2. While it runs (lockstep): the checkpoint and the logs are flushed and consistent.
  rig_config 5.0
  start_sim
  start_rig --wait-policy
  start_learn 1000
  wait_for '(( $(flaps_in run) >= 20 ))' 60 || fail "heave learn did not reach 20 flaps"
  interrupt_learn run
  [[ -f run/checkpoint.toml && ! -f run/checkpoint.toml.tmp ]] || fail "no final checkpoint"
  "$PROBE" check-run run --min-flaps 1 || fail "run directory check after the interrupt"
  rig_holds_without_fault READY
  note "interrupted while running after $(flaps_in run) flaps: $(tail -n 1 learn.log)"
  shutdown_rig_and_sim
}

# forge_after_flaps UNSIGNED_FLAG: runs heave learn, and after 10 flaps one forged policy.
forge_after_flaps() {
  start_sim
  start_rig "$@" --wait-policy
  start_learn "$FLAPS" "$@"
  wait_for '(( $(budget_flaps_logged) >= 10 ))' 90 || fail "heave learn did not reach 10 flaps"
  "$PROBE" forge --lcm-url "$URL" --timeout 10 > forge.log 2>&1 || fail "forge: $(cat forge.log)"
  FORGED_AT_MS=$(($(date +%s%N) / 1000000))
  cat forge.log
}

case_forged_unsigned() {
  rig_config 5.0
  FLAPS=1000
  forge_after_flaps --unsigned
  grep -q "WARNING: NO KEY CONFIGURED, UNSIGNED OPERATION ALLOWED" rig.log || fail "the unsigned rig was quiet about it"
  grep -q "rig TOOK the forged policy" forge.log || fail "the unsigned rig refused the forgery: nothing to detect"
  wait_for "grep -qs 'stop requested: .*another sender on the LCM network is driving the rig' run/session.log" 2 ||
    fail "heave learn did not notice the forged policy within 2 s"
  note "heave learn noticed within $(($(date +%s%N) / 1000000 - FORGED_AT_MS)) ms of the forger's report:" \
       "$(grep -o 'stop requested: [^:(]*' run/session.log)"
  wait_exit learn 30
  ((EXIT_CODE == 1)) || fail "heave learn exited $EXIT_CODE after another sender took its run (expected 1)"
  grep -q "FAILED: .*another sender on the LCM network is driving the rig.*Signing prevents this" learn.log ||
    fail "heave learn's verdict does not name the forgery and signing: $(tail -n 1 learn.log)"
  ! grep -q "did not confirm the stop" run/session.log || fail "the rig did not confirm the STOP"
  rig_holds_without_fault READY
  shutdown_rig_and_sim
}

case_forged_signed() {
  rig_config 5.0
  FLAPS=60
  forge_after_flaps
  grep -q "rig refused the forged policy: .*unsigned" forge.log || fail "the signed rig did not refuse the forgery"
  wait_exit learn 200
  ((EXIT_CODE == 0)) || fail "heave learn exited $EXIT_CODE (expected 0: the forgery never reached the core)"
  grep -q "finished: flap budget of $FLAPS reached" learn.log || fail "heave learn did not finish on its budget"
  ! grep -q "another sender" run/session.log || fail "a forged policy ran on a signed rig"
  "$PROBE" check-run run --min-flaps "$FLAPS" || fail "run directory check"
  shutdown_rig_and_sim
}

case_disk_full() {
  rig_config 5.0
  mkdir -p disk
  mount -t tmpfs -o size=8m,mode=0755 heave-e2e-disk disk ||
    { echo "SKIP: cannot mount a tmpfs in this mount namespace" >&2; exit 77; }
  start_sim
  start_rig --wait-policy
  start_learn 80 --out disk/run
  wait_for '(( $(flaps_in disk/run) >= 25 ))' 90 || fail "heave learn did not reach 25 flaps"
  # Fill what is left, as a log disk fills: the next record that needs a page fails (ENOSPC).
  dd if=/dev/zero of=disk/filler bs=4k 2>/dev/null || true
  local at
  at=$(flaps_in disk/run)
  note "disk full after $at flaps ($(df -k disk | awk 'NR == 2 {print $4}') KiB free)"
  wait_exit learn 40
  ((EXIT_CODE == 1)) || fail "heave learn exited $EXIT_CODE on a full disk (expected 1)"
  tail -n 1 learn.log | grep -q "FAILED: the run directory cannot be written (.*No space left on device.*); the rig was stopped" ||
    fail "heave learn's last line does not name the full disk and the stop: $(tail -n 1 learn.log)"
  rig_holds_without_fault READY
  # The log holds every record before the failure: with space again the run resumes to its budget.
  rm -f disk/filler
  "$HEAVE" learn --resume disk/run --lcm-url "$URL" --key-file "$KEY" > resume.log 2>&1 &
  PIDS[learn]=$!
  wait_exit learn 200
  ((EXIT_CODE == 0)) || fail "heave learn --resume after the full disk exited $EXIT_CODE: $(tail -n 3 resume.log)"
  "$PROBE" check-run disk/run --min-flaps 80 || fail "run directory check after the resume"
  note "resumed: $(sed -n 's/.*\(resume: [0-9]* flaps\).*/\1/p' disk/run/session.log | head -n 1)"
  shutdown_rig_and_sim
  umount disk
}
