#!/usr/bin/env bash
# Tiny smoke of `heave bench learn`: 2 seeds, 50 flaps, every algorithm (CMA-ES through its
# driver and `heave evaluate`) on the noisy bowl, no sweep; the tables, CSVs and PNG must appear,
# every run must spend exactly its budget, and the curves must start at the start point.
set -euo pipefail
heave=$1 driver=$2 out=$3
rm -rf "$out"
"$heave" bench learn --tasks bowl --seeds 2 --flaps 50 --eval-every 10 --no-sweep --out "$out" --cmaes-driver "$driver"
for f in runs.csv summary.csv table.md curves-bowl.dat curves-bowl.png; do
  [[ -s $out/$f ]] || { echo "missing $out/$f"; exit 1; }
done
# 14 algorithms x 2 seeds, each trace ending at flap 50.
n=$(awk -F, 'NR > 1 && $5 == 50' "$out/runs.csv" | wc -l)
[[ $n -eq 28 ]] || { echo "expected 28 runs ending at 50 flaps, got $n"; exit 1; }
# Every run starts at the start point of the bowl: fraction 0.
bad=$(awk -F, 'NR > 1 && $5 == 0 && ($6 > 1e-9 || $6 < -1e-9)' "$out/runs.csv" | wc -l)
[[ $bad -eq 0 ]] || { echo "runs not starting at the bowl's start: $bad"; exit 1; }
grep -q "| wp-reshaped-shell |" "$out/table.md"
grep -q "| wp-antithetic-reshaped-shell |" "$out/table.md"
grep -q "| wp-capped-reshaped-shell |" "$out/table.md"
grep -q "| cmaes |" "$out/table.md"
echo "smoke ok"
