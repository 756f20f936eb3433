#!/usr/bin/env python3
"""Checks heave-sim's and heave-rig's --candump logs of one run (candump_programs_test.sh), read with
python3-can's CanutilsLogReader, the reader of can-utils' candump -l format:
  - every line is a frame python-can reads (none skipped), on the bus's interface name;
  - timestamps never go back within a log and lie within the run's wall-clock window;
  - heave-sim's log opens with the four devices' boot-up heartbeats (701#00..704#00);
  - heave-sim received exactly the SYNCs it reported, and the rig sent them in the same order;
  - every SYNC heave-sim received is answered by the five device TPDOs before the next SYNC (there is
    no counter echo in CANopen: an answer is what follows its SYNC, docs/can.md "Timing");
  - the TPDOs heave-rig received are, in order, the ones heave-sim sent.
"""
import argparse
import sys

import can

SYNC = 0x080
DEVICE_TPDOS = (0x181, 0x182, 0x183, 0x184, 0x284)  # docs/can.md's default mapping
BOOT_UPS = (0x701, 0x702, 0x703, 0x704)


def read(path, channel, start_s, end_s):
    with open(path) as f:
        lines = sum(1 for line in f if line.strip())
    msgs = list(can.io.CanutilsLogReader(path))
    problems = []
    if len(msgs) != lines:
        problems.append(f"{path}: python-can read {len(msgs)} frames of {lines} lines")
    last = 0.0
    for i, m in enumerate(msgs):
        if m.channel != channel:
            problems.append(f"{path}:{i + 1}: channel {m.channel!r}, expected {channel!r}")
            break
        if m.timestamp < last:
            problems.append(f"{path}:{i + 1}: timestamp {m.timestamp:.6f} before the previous {last:.6f}")
            break
        if not start_s <= m.timestamp <= end_s:
            problems.append(f"{path}:{i + 1}: timestamp {m.timestamp:.6f} outside the run [{start_s:.6f}, {end_s:.6f}]")
            break
        if m.is_extended_id or m.is_remote_frame or m.is_error_frame:
            problems.append(f"{path}:{i + 1}: not an 11-bit data frame: {m}")
            break
        last = m.timestamp
    return msgs, problems


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sim", required=True)
    ap.add_argument("--rig", required=True)
    ap.add_argument("--channel", required=True)
    ap.add_argument("--sim-syncs", type=int, required=True)
    ap.add_argument("--start-us", type=int, required=True)
    ap.add_argument("--end-us", type=int, required=True)
    a = ap.parse_args()
    start_s, end_s = a.start_us / 1e6, a.end_us / 1e6
    sim, problems = read(a.sim, a.channel, start_s, end_s)
    rig, more = read(a.rig, a.channel, start_s, end_s)
    problems += more

    first_ids = tuple(m.arbitration_id for m in sim[:4])
    if first_ids != BOOT_UPS or any(bytes(m.data) != b"\x00" for m in sim[:4]):
        problems.append(f"sim log opens with {[hex(i) for i in first_ids]}, not the four boot-up heartbeats")

    sim_syncs = [bytes(m.data) for m in sim if m.arbitration_id == SYNC]
    rig_syncs = [bytes(m.data) for m in rig if m.arbitration_id == SYNC]
    if len(sim_syncs) != a.sim_syncs:
        problems.append(f"sim log holds {len(sim_syncs)} SYNCs, heave-sim reported {a.sim_syncs}")
    if rig_syncs[: len(sim_syncs)] != sim_syncs:
        problems.append("the SYNCs heave-sim received are not, in order, the ones heave-rig sent")

    # Each SYNC is answered by every device TPDO exactly once before the next SYNC (the SYNCs of the
    # rig's first cycles are all answered: the devices are operational before the first SYNC).
    unanswered = 0
    pending = None
    for m in sim + [None]:
        if m is None or m.arbitration_id == SYNC:
            if pending is not None and sorted(pending) != sorted(DEVICE_TPDOS):
                unanswered += 1
            if m is not None:
                pending = []
        elif pending is not None and m.arbitration_id in DEVICE_TPDOS:
            pending.append(m.arbitration_id)
    if unanswered:
        problems.append(f"{unanswered} SYNCs in the sim log lack exactly one answer from each of the five TPDOs")

    sim_tpdos = [(m.arbitration_id, bytes(m.data)) for m in sim if m.arbitration_id in DEVICE_TPDOS]
    rig_tpdos = [(m.arbitration_id, bytes(m.data)) for m in rig if m.arbitration_id in DEVICE_TPDOS]
    if sim_tpdos != rig_tpdos:
        problems.append(f"heave-rig received {len(rig_tpdos)} TPDOs, heave-sim sent {len(sim_tpdos)} (or others)")
    if len(sim_syncs) < 100:
        problems.append(f"only {len(sim_syncs)} SYNCs: the run did not get going")

    for p in problems:
        print("check_candump:", p, file=sys.stderr)
    print(f"check_candump: sim {len(sim)} frames, rig {len(rig)} frames, {len(sim_syncs)} SYNCs, "
          f"{len(sim_tpdos)} TPDOs")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
