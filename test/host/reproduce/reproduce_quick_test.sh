#!/usr/bin/env bash
# `heave reproduce --quick` end to end (docs/reproduce.md): every figure's PNG and CSV, report.md with
# a row and a section per figure and a verdict each; an unknown figure id is a usage error (exit 2)
# that names the valid ids. No network: the figures run in-process.
#   reproduce_quick_test.sh HEAVE WORK_DIR
set -euo pipefail
if [[ $# -ne 2 ]]; then
  echo "usage: $0 HEAVE WORK_DIR" >&2
  exit 2
fi
HEAVE=$1 WORK=$2
rm -rf "$WORK"
mkdir -p "$WORK"

set +e
"$HEAVE" reproduce --figure 4-1a,nope --quick --out "$WORK/bad" 2> "$WORK/bad.err"
rc=$?
set -e
[[ $rc -eq 2 ]] || { echo "unknown figure: exit $rc, expected 2" >&2; exit 1; }
grep -q "nope" "$WORK/bad.err" && grep -q "4-1a, 4-1b" "$WORK/bad.err" ||
  { echo "unknown figure: the error does not name it and the valid ids:" >&2; cat "$WORK/bad.err" >&2; exit 1; }
[[ ! -e "$WORK/bad" ]] || { echo "unknown figure: $WORK/bad was created" >&2; exit 1; }

start=$(date +%s)
"$HEAVE" reproduce --quick --jobs 2 --out "$WORK/out" > "$WORK/stdout" 2> "$WORK/stderr" ||
  { echo "heave reproduce --quick failed:" >&2; cat "$WORK/stderr" >&2; exit 1; }
echo "heave reproduce --quick --jobs 2: $(( $(date +%s) - start )) s"
report="$WORK/out/report.md"
ids=$(sed -n 's/^| \([0-9]-[0-9a-z]*\) | \*\*.*$/\1/p' "$report")
count=$(echo "$ids" | wc -w)
[[ $count -ge 9 ]] || { echo "report.md lists $count figures, expected at least 9" >&2; cat "$report" >&2; exit 1; }
for id in $ids; do
  for ext in png csv; do
    [[ -s "$WORK/out/$id.$ext" ]] || { echo "missing $id.$ext" >&2; exit 1; }
  done
  grep -q "^## Fig. $id:" "$report" || { echo "report.md: no section for $id" >&2; exit 1; }
done
if grep -E '^\| [0-9]' "$report" | grep -vqE '\*\*(reproduced|partly|not reproduced)\*\*'; then
  echo "report.md: a row without a verdict" >&2
  exit 1
fi
grep -E '^\| [0-9]' "$report"
