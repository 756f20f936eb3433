#!/usr/bin/env bash
# Regenerates the learning-efficiency tables and curves of docs/benchmarks.md.
#   bench/learn/run_learning_bench.sh BUILD_DIR OUT_DIR [SEEDS] [JOBS]
# 1. the 9-setting sweep of every algorithm (rigid wing, seeds 1001-1003, 500 flaps);
# 2. the second sweep, grid centred at 2x, for every algorithm with two knobs (all but NLopt's);
# 3. every algorithm on every task with the best setting of either sweep, SEEDS seeds x 1000 flaps.
# About 25 min on an idle 2-core machine with JOBS=2 (rubber and pitching flaps cost ~5x a rigid one).
set -euo pipefail
BUILD=$(cd "$1" && pwd) OUT=$2 SEEDS=${3:-15} JOBS=${4:-2}
SRC=$(cd "$(dirname "$0")/../.." && pwd)
HEAVE=$BUILD/host/heave DRIVER=$SRC/scripts/cmaes_driver.py
mkdir -p "$OUT"
nice -n 10 "$HEAVE" bench learn --sweep-only --sweep-seeds 3 --sweep-flaps 500 --eval-every 10 --jobs "$JOBS" \
  --out "$OUT/sweep1" --cmaes-driver "$DRIVER"
nice -n 10 "$HEAVE" bench learn --sweep-only --grid-centre 2 \
  --algorithms wp-gaussian,wp-shell,wp-reshaped,wp-reshaped-shell,wp-antithetic-shell,wp-antithetic-reshaped-shell,spsa,ars,pgpe,cmaes \
  --sweep-seeds 3 \
  --sweep-flaps 500 --eval-every 10 --jobs "$JOBS" --out "$OUT/sweep2" --cmaes-driver "$DRIVER"
nice -n 10 "$HEAVE" bench learn --tasks rigid,bowl,rubber,pitching --seeds "$SEEDS" --flaps 1000 --eval-every 10 \
  --jobs "$JOBS" --sweep-from "$OUT/sweep1/sweep.csv,$OUT/sweep2/sweep.csv" --out "$OUT/main" --cmaes-driver "$DRIVER"
echo "tables: $OUT/main/table.md; curves: $OUT/main/curves-*.png"
