#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ (clang, ASan + UBSan: the fuzz preset) and fuzzes each for
# a while, starting from the seed corpora in fuzz/corpus/ (docs/hardening.md).
#   scripts/fuzz.sh            30 s per target (what CI runs)
#   scripts/fuzz.sh 600        a long run: 10 min per target (any number of seconds)
#   scripts/fuzz.sh 600 fuzz_policy_handler   only the named targets
#   scripts/fuzz.sh --seeds    rewrite the seeds in fuzz/corpus/ from fuzz/make_seeds.cpp
#   scripts/fuzz.sh --merge    add the inputs of build/fuzz/corpus/ that bring new coverage to fuzz/corpus/
#   HEAVE_FUZZ_SEED=N          libFuzzer's -seed=N (the README's test command fixes it: see scripts/test.sh)
#   HEAVE_FUZZ_JOBS=N          targets fuzzed at once (default 2, one per core of the CI machine)
# New inputs go to build/fuzz/corpus/<target> (kept between runs, never into the repository); a
# crash or a violated invariant leaves its input in build/fuzz/artifacts/ and fails the script.
set -euo pipefail
cd "$(dirname "$0")/.."
targets_all=(fuzz_can_frames fuzz_rig_frames fuzz_policy_handler fuzz_command_handler fuzz_rig_config
             fuzz_waveform_validate fuzz_learn_config fuzz_canopen_sdo fuzz_canopen_decoders)

build=${HEAVE_BUILD_PREFIX:-build/}fuzz  # HEAVE_BUILD_PREFIX=build- builds in build-fuzz/
cmake --preset fuzz -B "$build" >/dev/null
cmake --build "$build" -j2 --target heave_fuzzers fuzz_make_seeds
bin=$build/fuzz

if [[ "${1:-}" == "--seeds" ]]; then
  "$bin/fuzz_make_seeds" fuzz/corpus firmware/config/rig.toml host/config/learn.toml  # rewrites the seeds, keeps merged inputs
  exit 0
fi
if [[ "${1:-}" == "--merge" ]]; then
  for t in "${targets_all[@]}"; do
    [[ -d "$build/corpus/$t" ]] && "$bin/$t" -merge=1 "fuzz/corpus/$t" "$build/corpus/$t" >"$build/$t.merge.log" 2>&1
    echo "$t: $(ls "fuzz/corpus/$t" | wc -l) inputs in fuzz/corpus/$t"
  done
  exit 0
fi
seconds=${1:-30}
[[ "$seconds" =~ ^[0-9]+$ && "$seconds" -gt 0 ]] || { echo "fuzz.sh: seconds per target must be a positive integer, got '$seconds'" >&2; exit 2; }
shift || true
targets=("$@")
[[ ${#targets[@]} -gt 0 ]] || targets=("${targets_all[@]}")

mkdir -p "$build/artifacts"
seed_opt=()
if [[ -n ${HEAVE_FUZZ_SEED:-} ]]; then
  [[ $HEAVE_FUZZ_SEED =~ ^[1-9][0-9]*$ ]] || { echo "fuzz.sh: HEAVE_FUZZ_SEED must be a positive integer, got '$HEAVE_FUZZ_SEED'" >&2; exit 2; }
  seed_opt=(-seed="$HEAVE_FUZZ_SEED")
fi
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# Two targets at a time, one per core (each libFuzzer run is one process): CI's 30 s per target
# then costs half the wall time. Each run's output stays in its own log.
jobs=${HEAVE_FUZZ_JOBS:-2}
[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || { echo "fuzz.sh: HEAVE_FUZZ_JOBS must be a positive integer, got '$jobs'" >&2; exit 2; }
for t in "${targets[@]}"; do
  [[ -x "$bin/$t" ]] || { echo "fuzz.sh: no target $t (known: ${targets_all[*]})" >&2; exit 2; }
  [[ -d fuzz/corpus/$t ]] || { echo "fuzz.sh: no seed corpus fuzz/corpus/$t (run scripts/fuzz.sh --seeds)" >&2; exit 2; }
done

fuzz_one() {  # target: fuzz it for $seconds; exit status is libFuzzer's
  local t=$1 work=$build/corpus/$1
  mkdir -p "$work"
  # -timeout: one input taking > 10 s is a hang; -rss_limit_mb guards against memory blow-ups.
  "$bin/$t" "${seed_opt[@]}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$build/artifacts/$t-" "$work" "fuzz/corpus/$t" >"$build/$t.log" 2>&1
}

declare -A pid_of=()
failed=()
reap_one() {  # wait for one run to end; note its target when it failed
  local done_pid rc=0 t
  wait -n -p done_pid "${pid_of[@]}" || rc=$?
  for t in "${!pid_of[@]}"; do
    if [[ ${pid_of[$t]} == "$done_pid" ]]; then unset "pid_of[$t]"; break; fi
  done
  [[ $rc -eq 0 ]] || failed+=("$t")
}
for t in "${targets[@]}"; do
  while [[ ${#pid_of[@]} -ge $jobs ]]; do reap_one; done
  echo "== $t: ${seconds} s"
  fuzz_one "$t" &
  pid_of[$t]=$!
done
while [[ ${#pid_of[@]} -gt 0 ]]; do reap_one; done
for t in "${failed[@]}"; do
  tail -n 60 "$build/$t.log"
  echo "fuzz.sh: $t FAILED: the input is in $build/artifacts/ (replay: $bin/$t FILE)" >&2
done
[[ ${#failed[@]} -eq 0 ]] || exit 1

summary=()
for t in "${targets[@]}"; do
  log=$build/$t.log
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -n 1 | cut -d' ' -f2)
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -n 1 | cut -d' ' -f2)
  summary+=("$(printf '%-24s %10s execs  cov %5s  ft %6s  corpus %5s' "$t" "$execs" "${cov:-?}" "${ft:-?}" \
                "$(ls "$build/corpus/$t" | wc -l)")")
done
echo "== fuzz summary (${seconds} s per target, ${jobs} at a time)"
printf '%s\n' "${summary[@]}"
