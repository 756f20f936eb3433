#!/usr/bin/env bash
# heave_lcmtypes.jar decodes what heave logs (docs/monitor.md §5): a short heave demo writes a run,
# DecodeTrials.java reads its events.lcmlog with the generated heave.trial_t on the classpath that
# scripts/spy.sh gives lcm-spy, and every decoded trial must equal its row of flaps.csv.
#   java_decode_test.sh HEAVE JAR SOURCE_DIR WORK_DIR
set -euo pipefail
HEAVE=$1 JAR=$2 SRC=$3 WORK=$4
ROOT=$(cd "$SRC/../.." && pwd)
rm -rf "$WORK" && mkdir -p "$WORK"
"$HEAVE" demo --flaps 15 --no-plot --out "$WORK/run" > "$WORK/demo.log" 2>&1 || { cat "$WORK/demo.log"; exit 1; }
CP=$(HEAVE_LCMTYPES_JAR=$JAR "$ROOT/scripts/spy.sh" --classpath)
java -cp "$CP" "$SRC/DecodeTrials.java" "$WORK/run/events.lcmlog" > "$WORK/decoded.csv"
# flaps.csv: rig_trial_index (4), policy_seq (5), reward (6, %.9g), rig_flags (12).
awk -F, 'NR > 1 { print $4 "," $5 "," $6 "," $12 }' "$WORK/run/flaps.csv" > "$WORK/expected.csv"
n=$(wc -l < "$WORK/decoded.csv")
[[ $n -eq $(wc -l < "$WORK/expected.csv") ]] || { echo "FAIL: $n decoded trials, $(wc -l < "$WORK/expected.csv") rows in flaps.csv"; exit 1; }
paste -d, "$WORK/decoded.csv" "$WORK/expected.csv" | awk -F, '
  { if ($1 != $5 || $2 != $6 || $4 != $8) { print "FAIL: line " NR ": decoded " $1 "," $2 "," $4 " logged " $5 "," $6 "," $8; bad = 1 }
    d = $3 - $7; if (d < 0) d = -d; s = $7 < 0 ? -$7 : $7
    if (d > 1e-8 * s + 1e-12) { print "FAIL: line " NR ": reward " $3 " decoded, " $7 " in flaps.csv"; bad = 1 } }
  END { exit bad }'
echo "PASS: $n HEAVE_TRIAL messages decoded by heave_lcmtypes.jar equal flaps.csv (first: $(head -n 1 "$WORK/decoded.csv"))"
