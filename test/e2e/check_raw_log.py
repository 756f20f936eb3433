#!/usr/bin/env python3
"""Checks the raw samples of a run directory's events.lcmlog (docs/design.md §6.3), from the log's
own bytes: HEAVE_RAW events are raw_batch_t (lcmtypes/heave/raw_batch_t.lcm), every sample's tick
follows the one before (no sample lost on the way), they span at least --min-seconds of the rig's
clock, and the last --rest-seconds of it are the rig at rest (not RUNNING: the excitation's
spin-down). Seconds are the samples' own rig time: a loaded machine's late ticks skip periods, so
counting ticks would understate it.

    check_raw_log.py RUN_DIR --min-seconds S [--rest-seconds R]

Exit 0 pass, 1 fail (naming what was wrong).
"""
import argparse
import os
import struct
import sys

SYNC = 0xEDA1DA01
EVENT_HEADER = struct.Struct(">IqqII")  # sync, event number, timestamp, channel length, data length
BATCH_HEADER = struct.Struct(">qh")  # utime, n (after the 8-byte fingerprint)
SAMPLE = struct.Struct(">qqbq8d")  # utime, tick, state, policy_seq, then eight doubles
RUNNING = 3  # status_t::RUNNING


def samples(path):
    data = open(path, "rb").read()
    offset = 0
    while offset < len(data):
        if offset + EVENT_HEADER.size > len(data):
            sys.exit(f"FAIL: {path}: an event header is cut at byte {offset}")
        sync, _, _, channel_len, data_len = EVENT_HEADER.unpack_from(data, offset)
        if sync != SYNC:
            sys.exit(f"FAIL: {path}: no event sync word at byte {offset}")
        offset += EVENT_HEADER.size
        channel = data[offset:offset + channel_len].decode()
        offset += channel_len
        payload = data[offset:offset + data_len]
        offset += data_len
        if channel != "HEAVE_RAW":
            continue
        _, n = BATCH_HEADER.unpack_from(payload, 8)
        if len(payload) != 8 + BATCH_HEADER.size + n * SAMPLE.size:
            sys.exit(f"FAIL: {path}: a HEAVE_RAW event of {len(payload)} bytes does not hold its {n} samples")
        for i in range(n):
            s = SAMPLE.unpack_from(payload, 8 + BATCH_HEADER.size + i * SAMPLE.size)
            yield s[0], s[1], s[2]  # utime [us], tick, state


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run_dir")
    p.add_argument("--min-seconds", type=float, required=True)
    p.add_argument("--rest-seconds", type=float, default=0.0)
    a = p.parse_args()
    utimes, ticks, states = [], [], []
    for utime, tick, state in samples(os.path.join(a.run_dir, "events.lcmlog")):
        utimes.append(utime)
        ticks.append(tick)
        states.append(state)
    if not ticks:
        sys.exit("FAIL: no raw samples in the log")
    gaps = [(ticks[i - 1], ticks[i]) for i in range(1, len(ticks)) if ticks[i] != ticks[i - 1] + 1]
    if gaps:
        sys.exit(f"FAIL: {len(gaps)} gaps in the ticks, the first from {gaps[0][0]} to {gaps[0][1]}")
    seconds = 1e-6 * (utimes[-1] - utimes[0])
    if seconds < a.min_seconds:
        sys.exit(f"FAIL: {seconds:.1f} s of raw samples, expected at least {a.min_seconds:.1f} s")
    last_running = max((i for i, s in enumerate(states) if s == RUNNING), default=-1)
    rest = 1e-6 * (utimes[-1] - (utimes[last_running] if last_running >= 0 else utimes[0]))
    if rest < a.rest_seconds:
        sys.exit(f"FAIL: {rest:.1f} s of samples after the last RUNNING tick, expected at least {a.rest_seconds:.1f} s")
    print(f"raw log: {len(ticks)} consecutive ticks over {seconds:.1f} s, the last {rest:.1f} s at rest after the flaps")


if __name__ == "__main__":
    main()
