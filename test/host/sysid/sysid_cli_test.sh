#!/bin/bash
# heave excite + heave sysid through the CLI (docs/sysid.md): a short in-process excitation, a fit
# whose plant file heave simulate reads unchanged, and the refusals with exit 2 and nothing written:
# a log with no raw samples, a cut log, a missing run, a one-replica bootstrap. And a fit's
# bootstrapped standard errors, and a refit from the fitted plant with the gust filter.
set -euo pipefail
heave=$1
plant=$2
work=$3
rm -rf "$work" && mkdir -p "$work"
cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$heave" excite --wing rigid --flaps 8 --spin-down 10 --seed 3 --out run > excite.out || fail "excite: $(cat excite.out)"
grep -q "finished" excite.out || fail "excite did not finish: $(cat excite.out)"

"$heave" sysid run --plant "$plant" --out fitted.toml > sysid.out 2>&1 || fail "sysid: $(cat sysid.out)"
grep -q "added_mass_coeff" sysid.out || fail "no estimate printed: $(cat sysid.out)"
grep -q "+-" sysid.out || fail "no standard error printed: $(cat sysid.out)"
grep -Eq "^  sine +[0-9.]+ \+- [0-9]" sysid.out || fail "no predicted reward of the sine with its standard error: $(cat sysid.out)"
[ -s fitted.toml ] || fail "no fitted.toml"
[ -s fitted_fit.png ] || fail "no plot"
grep -q "heave sysid:" fitted.toml || fail "fitted.toml says nothing of the fit"
"$heave" simulate --plant fitted.toml --preset sine --prescribed --flaps 2 > simulate.out || fail "heave simulate refuses fitted.toml"

# The turbulence as a process: the gust filter's stage is run and reported, and its plant file read.
"$heave" sysid run --plant fitted.toml --out gust.toml --gust-filter > gust.out 2>&1 || fail "sysid --gust-filter: $(cat gust.out)"
grep -Eq "^gust filter: .*polish: cost [0-9.e+]+ -> [0-9.e+]+ in [0-9]+ model runs" gust.out || fail "gust filter not reported: $(cat gust.out)"
[ -s gust_fit.png ] || fail "no plot of the gust filter's fit"
"$heave" simulate --plant gust.toml --preset sine --prescribed --flaps 2 > simulate.out || fail "heave simulate refuses gust.toml"

# A start without turbulence gives the filter nothing to go on: refused, nothing written.
sed 's/^relative_rms = .*/relative_rms = 0.0/' "$plant" > calm.toml
set +e
"$heave" sysid run --plant calm.toml --out calm_fit.toml --gust-filter > calm.out 2>&1; rc=$?
set -e
[ $rc -eq 2 ] || fail "--gust-filter with no turbulence: exit $rc, expected 2: $(cat calm.out)"
grep -q "has no turbulence" calm.out || fail "--gust-filter with no turbulence not explained: $(cat calm.out)"
[ ! -e calm_fit.toml ] || fail "calm_fit.toml written"

# Standard errors from a bootstrap: replicas of the run on the fitted plant, each refitted.
"$heave" sysid run --plant "$plant" --out boot.toml --no-plot --bootstrap 2 > boot.out 2>&1 || fail "sysid --bootstrap: $(cat boot.out)"
grep -q "standard errors: a parametric bootstrap's, 2 replicas" boot.out || fail "bootstrap not reported: $(cat boot.out)"
grep -q "output-error SE" boot.out || fail "the output-error standard errors are not kept: $(cat boot.out)"
[ -s boot.toml ] || fail "no boot.toml"
set +e
"$heave" sysid run --plant "$plant" --out one.toml --bootstrap 1 > one.out 2>&1; rc=$?
set -e
[ $rc -eq 2 ] || fail "--bootstrap 1: exit $rc, expected 2: $(cat one.out)"
grep -q "at least 2" one.out || fail "--bootstrap 1 not explained: $(cat one.out)"
[ ! -e one.toml ] || fail "one.toml written"

# The same run with its HEAVE_RAW events taken out (LCM event log framing: docs/sysid.md §2).
mkdir -p noraw && cp run/config.toml noraw/
python3 - run/events.lcmlog noraw/events.lcmlog <<'PY'
import struct, sys
src = open(sys.argv[1], 'rb').read()
out, at = bytearray(), 0
while at < len(src):
    sync, num, ts, clen, dlen = struct.unpack('>IqqII', src[at:at + 28])
    channel = src[at + 28:at + 28 + clen]
    end = at + 28 + clen + dlen
    if channel != b'HEAVE_RAW':
        out += src[at:end]
    at = end
open(sys.argv[2], 'wb').write(out)
PY
set +e
"$heave" sysid noraw --plant "$plant" --out noraw.toml > noraw.out 2>&1; rc=$?
set -e
[ $rc -eq 2 ] || fail "no raw samples: exit $rc, expected 2: $(cat noraw.out)"
grep -q "noraw/events.lcmlog: no raw samples" noraw.out || fail "message does not name the file and the fault: $(cat noraw.out)"
grep -q "heave excite" noraw.out || fail "no hint of heave excite: $(cat noraw.out)"
[ ! -e noraw.toml ] || fail "noraw.toml written"

mkdir -p cut && cp run/config.toml cut/
size=$(stat -c %s run/events.lcmlog)
head -c $((size - 100)) run/events.lcmlog > cut/events.lcmlog
set +e
"$heave" sysid cut --plant "$plant" --out cut.toml > cut.out 2>&1; rc=$?
set -e
[ $rc -eq 2 ] || fail "cut log: exit $rc, expected 2: $(cat cut.out)"
grep -q "cut/events.lcmlog: the event log is cut" cut.out || fail "message does not say the log is cut: $(cat cut.out)"
[ ! -e cut.toml ] || fail "cut.toml written"

set +e
"$heave" sysid missing --plant "$plant" --out missing.toml > missing.out 2>&1; rc=$?
set -e
[ $rc -eq 2 ] || fail "missing run: exit $rc, expected 2"
grep -q "missing/events.lcmlog: no event log" missing.out || fail "missing run not named: $(cat missing.out)"
echo "sysid CLI: ok"
