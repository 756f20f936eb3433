#!/usr/bin/env bash
# heave demo --prior and heave learn --prior through the CLI (docs/design.md §6.5): the run directory
# keeps the solved prior (config.toml [prior], prior.toml), the demo reports the flaps to 95 % of the
# true optimum, and a missing model file or a --prior on --resume is refused with exit 2.
#   prior_cli_test.sh HEAVE RIGID_PLANT_TOML SCRATCH_DIR
set -euo pipefail
heave=$1 plant=$2 scratch=$3
rm -rf "$scratch" && mkdir -p "$scratch"
fail() { echo "FAIL: $*" >&2; exit 1; }

# The demo with the true plant as its model: 95 % before the first flap.
out=$("$heave" demo --prior "$plant" --plant "$plant" --flaps 20 --no-plot --json --out "$scratch/demo" 2>/dev/null)
grep -q '"flaps_to_95": 0,' <<<"$out" || fail "demo --prior: expected flaps_to_95 0 in $out"
grep -q '"start": "prior"' <<<"$out" || fail "demo --prior: the start is not the prior's"
[[ -f $scratch/demo/prior.toml ]] || fail "demo --prior wrote no prior.toml"
grep -q '^\[prior\]' "$scratch/demo/config.toml" || fail "config.toml has no [prior]"
grep -q '^gradient = \[' "$scratch/demo/config.toml" || fail "config.toml's [prior] is not solved"
[[ $(wc -l <"$scratch/demo/optimum_trace.csv") -ge 21 ]] || fail "optimum_trace.csv is short"

# A model file that is not there: exit 2, naming it, before anything is written.
set +e
msg=$("$heave" demo --prior "$scratch/none.toml" --flaps 20 --out "$scratch/bad" 2>&1); rc=$?
set -e
[[ $rc -eq 2 ]] || fail "demo --prior missing file: exit $rc, expected 2"
grep -q "none.toml" <<<"$msg" || fail "demo --prior missing file: the message does not name it: $msg"
[[ ! -e $scratch/bad ]] || fail "demo --prior missing file left a run directory"

# heave learn --prior over an LCM with no rig (memq://): the prior is solved and kept before the run
# fails for want of a rig (exit 1).
cat >"$scratch/learn.toml" <<TOML
[link]
rig_timeout_s = 0.5
heartbeat_s = 0.1
[prior]
path = "$(basename "$plant")"
trust_trials = 7
TOML
cp "$plant" "$scratch/"
set +e
"$heave" learn --config "$scratch/learn.toml" --lcm-url memq:// --out "$scratch/learn" --quiet >"$scratch/learn.out" 2>&1; rc=$?
set -e
[[ $rc -eq 1 ]] || fail "learn without a rig: exit $rc, expected 1 ($(cat "$scratch/learn.out"))"
grep -q "heave learn: prior" "$scratch/learn.out" || fail "learn did not report the prior: $(cat "$scratch/learn.out")"
[[ -f $scratch/learn/prior.toml ]] || fail "learn --prior wrote no prior.toml"
grep -q '^trust_trials = 7' "$scratch/learn/config.toml" || fail "learn's config.toml lost trust_trials"
grep -q '^model_reward = ' "$scratch/learn/config.toml" || fail "learn's config.toml has no solved prior"
grep -q "^path = '$scratch/$(basename "$plant")'" "$scratch/learn/config.toml" ||
  fail "the prior's path is not resolved next to the config: $(grep '^path' "$scratch/learn/config.toml")"
set +e
"$heave" learn --resume "$scratch/learn" --prior "$plant" >/dev/null 2>&1; rc=$?
set -e
[[ $rc -eq 2 ]] || fail "learn --resume --prior: exit $rc, expected 2"
echo "prior_cli_test: ok"
