#!/usr/bin/env python3
"""Checks, frame by frame, that heave-rig's boot in a candump -l log follows docs/can.md ("Boot
sequence"), independently of the C++ code: the log is read with python3-can's CanutilsLogReader and
the SDO frames are decoded here (CiA 301 command specifiers). Checked, per boot (a boot begins with
the rig's NMT reset communication; resets repeated before any SDO belong to the same boot, and a
last reset with no SDO after it, e.g. at exit, is not judged as a boot):
  - the first frame the rig sends is NMT reset communication to all nodes (000#8200);
  - every node's boot-up heartbeat (70n#00) comes before any SDO request to it;
  - one SDO transfer at a time per node, each request answered, toggle bits alternating, no abort
    (unless --expect-abort NODE:INDEX: then that abort must come, and no new SDO request to any node
    and no NMT start may follow in that boot);
  - the identity uploads (1000h, 1018h:01, 1018h:02) come before any SDO download to that node;
  - a PDO is made invalid (bit 31 of 18xxh:01 / 14xxh:01) before any write to its mapping object,
    whose count (sub 0) is written 0 before the entries and then the number of entries written; the
    transmission type written is 1; the PDO is made valid again (same COB-ID) after its mapping;
  - encoders (device type profile 406) have 6501h uploaded; the drive gets 6076h, 6075h and
    6060h = 10, whose download precedes the 6061h upload, which reads 10;
  - NMT start (01 n) only after every node's configuration finished, in node id order, no SDO after;
  - no SYNC and no RPDO before the last node's NMT start;
  - the drive's first controlwords after start walk 0x0006 -> 0x0007 -> 0x000F (0x0000 before),
    and target torque (6071h) is non-zero only after the drive's TPDO1 statusword reported
    Operation enabled (statusword & 0x6F == 0x27), and only with enable operation in the same RPDO.
Usage: check_boot_order.py LOG [--nodes 1,2,3,4] [--drive 4] [--expect-abort NODE:INDEX ...]
       check_boot_order.py --self-test
Exit 0 pass, 1 a broken order (each named by the log's line number and timestamp), 2 bad usage.
"""
import argparse
import sys

NMT, SYNC, SDO_TX, SDO_RX, HEARTBEAT = 0x000, 0x080, 0x580, 0x600, 0x700
NMT_START, NMT_RESET_COMM = 0x01, 0x82
TPDO1, RPDO1 = 0x180, 0x200
RPDO_BASES = (0x200, 0x300, 0x400, 0x500)  # CiA 301 predefined connection set
TPDO_COMM, RPDO_COMM, MAPPING_OFFSET = 0x1800, 0x1400, 0x200  # 18xxh -> 1Axxh, 14xxh -> 16xxh
IDENTITY = ((0x1000, 0), (0x1018, 1), (0x1018, 2))
HEARTBEAT_TIME, ENCODER_RESOLUTION, RATED_TORQUE, RATED_CURRENT = 0x1017, 0x6501, 0x6076, 0x6075
MODES_OF_OPERATION, MODES_DISPLAY, CYCLIC_SYNC_TORQUE = 0x6060, 0x6061, 10
PROFILE_ENCODER = 406
COB_INVALID = 0x80000000
CW_SHUTDOWN, CW_SWITCH_ON, CW_ENABLE, CW_ENABLE_MASK = 0x0006, 0x0007, 0x000F, 0x008F
SW_STATE_MASK, SW_OPERATION_ENABLED = 0x6F, 0x27
# Which controlword may follow which until the first enable operation (CiA 402 transitions 2, 3, 4).
WALK_NEXT = {None: (0x0000, CW_SHUTDOWN), 0x0000: (CW_SHUTDOWN,), CW_SHUTDOWN: (CW_SWITCH_ON,),
             CW_SWITCH_ON: (CW_ENABLE,)}


class Frame:
    def __init__(self, line, ts, cob, data):
        self.line, self.ts, self.cob, self.data = line, ts, cob, bytes(data)

    def __str__(self):
        return f"line {self.line} ({self.ts:.6f}) {self.cob:03X}#{self.data.hex().upper()}"


def read_log(path):
    """The log's frames with their line numbers; python-can must read every non-blank line."""
    import can  # Debian's python3-can

    with open(path) as f:
        lines = [i + 1 for i, text in enumerate(f) if text.strip()]
    msgs = list(can.io.CanutilsLogReader(path))
    if len(msgs) != len(lines):
        raise ValueError(f"{path}: python-can read {len(msgs)} frames of {len(lines)} lines")
    return [Frame(line, m.timestamp, m.arbitration_id, m.data[: m.dlc]) for line, m in zip(lines, msgs)
            if not (m.is_extended_id or m.is_remote_frame or m.is_error_frame)]  # not CANopen frames


class Transfer:
    """One SDO transfer as its frames show it (CiA 301 expedited or segmented)."""

    def __init__(self, frame, node, upload, index, sub):
        self.first, self.node, self.upload, self.index, self.sub = frame, node, upload, index, sub
        self.data, self.size, self.toggle = bytearray(), None, 0
        self.expedited, self.last_segment, self.segmented = True, False, False
        self.awaiting, self.phase = True, "initiate"
        self.abort = None  # (code, sent by the rig)

    def value(self):
        return int.from_bytes(bytes(self.data[:4]).ljust(4, b"\0"), "little")

    def name(self):
        return f"{'upload' if self.upload else 'download'} {self.index:04X}h:{self.sub:02X} of node {self.node}"


class Boot:
    def __init__(self, frame, nodes):
        self.start, self.bootup, self.pending, self.started = frame, set(), {}, []
        self.identity = {n: set() for n in nodes}
        self.done = {n: set() for n in nodes}  # (index, sub, "u"/"d") of each successful transfer
        self.profile = {}
        self.pdo = {}  # (node, comm index) -> state of its reconfiguration
        self.sdo_seen, self.stopped_by, self.aborts = False, None, set()
        self.reported = set()
        self.walk, self.op_enabled_seen, self.mode_written, self.mode_confirmed = [], False, False, False


class Checker:
    def __init__(self, nodes, drive, expect_abort):
        self.nodes, self.drive, self.expect_abort = nodes, drive, set(expect_abort)
        self.problems, self.aborts_seen = [], set()
        self.counts = dict(frames=0, boots=0, uploads=0, downloads=0, segmented=0, pdos_remapped=0,
                           nmt_starts=0, syncs=0, rpdos=0, expected_aborts=0)
        self.rig_sent_any, self.boot, self.configured_boot = False, None, None  # the last boot with SDO traffic

    def bad(self, frame, text):
        self.problems.append(f"{frame}: {text}")

    def once(self, key, frame, text):  # a rule broken on every tick is named at its first frame only
        if key not in self.boot.reported:
            self.boot.reported.add(key)
            self.bad(frame, text)

    def feed(self, f):
        self.counts["frames"] += 1
        rig_sent = f.cob in (NMT, SYNC) or SDO_RX < f.cob < SDO_RX + 128 or any(
            b < f.cob < b + 128 for b in RPDO_BASES)
        if rig_sent and not self.rig_sent_any:
            self.rig_sent_any = True
            if f.cob != NMT or f.data != bytes([NMT_RESET_COMM, 0]):
                self.bad(f, "the rig's first frame is not NMT reset communication to all nodes (000#8200)")
        if f.cob == NMT:
            self.on_nmt(f)
        elif self.boot is None:
            return
        elif f.cob == SYNC:
            self.counts["syncs"] += 1
            if not self.all_started():
                self.once("sync", f, f"SYNC before every node's NMT start (started: {self.boot.started or 'none'})")
        elif HEARTBEAT < f.cob < HEARTBEAT + 128:
            if f.data == b"\x00":
                self.boot.bootup.add(f.cob - HEARTBEAT)
        elif SDO_RX < f.cob < SDO_RX + 128:
            self.on_sdo_request(f, f.cob - SDO_RX)
        elif SDO_TX < f.cob < SDO_TX + 128:
            self.on_sdo_response(f, f.cob - SDO_TX)
        elif f.cob == RPDO1 + self.drive:
            self.on_rpdo(f)
        elif f.cob == TPDO1 + self.drive and len(f.data) >= 2 and self.boot.started:
            if int.from_bytes(f.data[:2], "little") & SW_STATE_MASK == SW_OPERATION_ENABLED:
                self.boot.op_enabled_seen = True

    def finish(self):
        if self.boot is not None:
            self.end_boot()
        for node, index in sorted(self.expect_abort - self.aborts_seen):
            self.problems.append(f"end of log: no SDO abort of node {node}'s {index:04X}h, which --expect-abort names")
        if self.boot is None:
            self.problems.append("end of log: the rig sent no NMT reset communication (no boot in the log)")
            return
        if not self.boot.sdo_seen and self.configured_boot is not None:
            self.boot = self.configured_boot  # a reset with nothing after it (at exit) is no boot of its own
        if not self.boot.sdo_seen:
            self.problems.append("end of log: no boot got as far as SDO (no node answered NMT reset communication "
                                 f"with its boot-up: heard {sorted(self.boot.bootup) or 'none'})")
        elif not self.expect_abort and not self.all_started():
            self.problems.append(f"end of log: the last boot never started every node (started: "
                                 f"{self.boot.started or 'none'}; unfinished: {self.unfinished_text()})")

    # ---- NMT and boots -------------------------------------------------------------------------
    def end_boot(self):
        for t in self.boot.pending.values():
            self.bad(t.first, f"SDO {t.name()} never answered (the boot or the log ended first)")

    def on_nmt(self, f):
        if len(f.data) != 2:
            return self.bad(f, f"NMT frame of {len(f.data)} bytes, CiA 301 says 2")
        cmd, node = f.data
        b = self.boot
        if cmd == NMT_RESET_COMM:
            if b is None or b.sdo_seen or b.started:  # else a repeat while waiting for boot-ups
                if b is not None:
                    self.end_boot()
                self.counts["boots"] += 1
                self.boot = Boot(f, self.nodes)
            return None
        if b is None:
            return self.bad(f, "an NMT command before the first NMT reset communication")
        if cmd != NMT_START:
            return None
        self.counts["nmt_starts"] += 1
        if b.stopped_by is not None:
            return self.once("start_after_abort", f, f"NMT start after the boot stopped at the SDO abort of {b.stopped_by}")
        targets = self.nodes if node == 0 else [node]
        for n in targets:
            if n not in self.nodes:
                self.bad(f, f"NMT start to node {n}, which is not one of --nodes {self.nodes}")
            elif b.started and n <= b.started[-1]:
                self.bad(f, f"NMT start to node {n} after node {b.started[-1]}: not in node id order")
        if self.unfinished():
            self.once("start_early", f, f"NMT start before every node's configuration finished: {self.unfinished_text()}")
        b.started += [n for n in targets if n not in b.started]
        return None

    def all_started(self):
        return all(n in self.boot.started for n in self.nodes)

    def missing(self, n):
        """What node n's configuration still lacks (docs/can.md, boot step 2), [] when it finished."""
        b, done = self.boot, self.boot.done[n]
        need = [(i, s, "u") for i, s in IDENTITY] + [(HEARTBEAT_TIME, 0, "d")]
        if b.profile.get(n) == PROFILE_ENCODER:
            need.append((ENCODER_RESOLUTION, 0, "u"))
        if n == self.drive:
            need += [(RATED_TORQUE, 0, "d"), (RATED_CURRENT, 0, "d"), (MODES_OF_OPERATION, 0, "d"),
                     (MODES_DISPLAY, 0, "u")]
        out = [f"{'upload' if k == 'u' else 'download'} {i:04X}h:{s:02X}" for i, s, k in need if (i, s, k) not in done]
        pdos = {c: st for (node, c), st in b.pdo.items() if node == n}
        if not any(TPDO_COMM <= c < TPDO_COMM + 0x200 and st["remapped"] for c, st in pdos.items()):
            out.append("a TPDO mapped and made valid")
        if n == self.drive and not any(RPDO_COMM <= c < RPDO_COMM + 0x200 and st["remapped"] for c, st in pdos.items()):
            out.append("its RPDO mapped and made valid")
        # A PDO left invalid with nothing mapped is one rig.toml does not use; one with entries must be valid again.
        out += [f"{c:04X}h still invalid" for c, st in pdos.items() if st["invalid"] and (st["entries"] or st["count"])]
        if n in b.pending:
            out.append(f"the {b.pending[n].name()} under way")
        return out

    def unfinished(self):
        return [n for n in self.nodes if self.missing(n)]

    def unfinished_text(self):
        return "; ".join(f"node {n} lacks {', '.join(self.missing(n))}" for n in self.unfinished()) or "none"

    # ---- process data after start --------------------------------------------------------------
    def on_rpdo(self, f):
        self.counts["rpdos"] += 1
        b = self.boot
        if not self.all_started():
            return self.once("rpdo", f, "RPDO to the drive before every node's NMT start")
        if len(f.data) < 4:
            return self.once("rpdo_len", f, f"the drive's RPDO1 has {len(f.data)} bytes, docs/can.md says 4")
        cw = int.from_bytes(f.data[:2], "little")
        torque = int.from_bytes(f.data[2:4], "little", signed=True)
        if CW_ENABLE not in b.walk and (not b.walk or b.walk[-1] != cw):
            prev = b.walk[-1] if b.walk else None
            if cw not in WALK_NEXT.get(prev, ()):
                self.once("walk", f, f"controlword 0x{cw:04X} after {'NMT start' if prev is None else f'0x{prev:04X}'}: "
                                     "the first enable walks 0x0000 ... 0x0006 -> 0x0007 -> 0x000F (CiA 402)")
            b.walk.append(cw)
        if torque != 0 and not b.op_enabled_seen:
            self.once("torque", f, f"target torque {torque} before the drive's statusword reported Operation enabled")
        elif torque != 0 and cw & CW_ENABLE_MASK != CW_ENABLE:
            self.once("torque_cw", f, f"target torque {torque} with controlword 0x{cw:04X}, not enable operation")
        return None

    # ---- SDO frames (CiA 301 §7.2.4.3) ---------------------------------------------------------
    def on_sdo_request(self, f, node):
        b = self.boot
        b.sdo_seen, self.configured_boot = True, b
        if node not in self.nodes:
            return self.once(("node", node), f, f"SDO request to node {node}, which is not one of --nodes {self.nodes}")
        if b.started:
            self.once("sdo_after_start", f, "SDO request after NMT start (the tick sends only SYNC and RPDOs)")
        if node not in b.bootup:
            self.once(("bootup", node), f, f"SDO request to node {node} before its boot-up heartbeat")
        if len(f.data) != 8:
            return self.bad(f, f"SDO request of {len(f.data)} bytes, CiA 301 says 8")
        ccs, t = f.data[0] >> 5, b.pending.get(node)
        if b.stopped_by is not None and t is None and ccs != 4:  # finishing or cancelling transfers is fine
            self.once(("after_abort", node), f, f"SDO request to node {node} after the boot stopped at the abort of "
                                                f"{b.stopped_by}")
        if ccs == 4:  # the rig aborts (its timeout, 05040000h)
            if t is None:
                return self.bad(f, f"SDO abort to node {node} with no transfer under way")
            t.abort = (int.from_bytes(f.data[4:8], "little"), True)
            return self.complete(t, f)
        if t is not None and t.awaiting:
            return self.bad(f, f"second SDO request to node {node} before the response to {t.first} "
                               "(one transfer at a time per node)")
        if t is None:
            return self.initiate(f, node, ccs)
        toggle = f.data[0] >> 4 & 1
        if ccs != (3 if t.upload else 0):
            b.pending.pop(node)
            return self.bad(f, f"command specifier {ccs} in the segmented {t.name()}")
        if toggle != t.toggle:
            self.bad(f, f"toggle bit {toggle} in a segment request of the {t.name()}, expected {t.toggle}")
        if not t.upload:
            t.data += f.data[1 : 8 - (f.data[0] >> 1 & 7)]
            t.last_segment = bool(f.data[0] & 1)
        t.awaiting, t.phase, t.segmented = True, "segment", True
        return None

    def initiate(self, f, node, ccs):
        if ccs not in (1, 2):
            return self.bad(f, f"SDO request with command specifier {ccs} to node {node} with no transfer under way "
                               "(expected 1 initiate download or 2 initiate upload; block transfers are not used)")
        index, sub = int.from_bytes(f.data[1:3], "little"), f.data[3]
        t = Transfer(f, node, ccs == 2, index, sub)
        if ccs == 1:
            e, s, n = f.data[0] >> 1 & 1, f.data[0] & 1, f.data[0] >> 2 & 3
            t.expedited = bool(e)
            if e:
                t.data += f.data[4 : 8 - n if s else 8]
            elif s:
                t.size = int.from_bytes(f.data[4:8], "little")
        self.boot.pending[node] = t
        return None

    def on_sdo_response(self, f, node):
        t = self.boot.pending.get(node)
        if t is None or not t.awaiting:
            return self.bad(f, f"SDO response from node {node} with no request under way")
        if len(f.data) != 8:
            return self.bad(f, f"SDO response of {len(f.data)} bytes, CiA 301 says 8")
        scs, d0 = f.data[0] >> 5, f.data[0]
        same_object = int.from_bytes(f.data[1:3], "little") == t.index and f.data[3] == t.sub
        t.awaiting = False
        if scs == 4:
            t.abort = (int.from_bytes(f.data[4:8], "little"), False)
            return self.complete(t, f)
        expect = {("initiate", False): 3, ("initiate", True): 2, ("segment", False): 1, ("segment", True): 0}
        if scs != expect[(t.phase, t.upload)] or (t.phase == "initiate" and not same_object):
            self.boot.pending.pop(node)
            return self.bad(f, f"the response does not answer the {t.name()} of {t.first}")
        if t.phase == "initiate" and t.upload:
            e, s, n = d0 >> 1 & 1, d0 & 1, d0 >> 2 & 3
            if e:
                t.data += f.data[4 : 8 - n if s else 8]
                return self.complete(t, f)
            t.size = int.from_bytes(f.data[4:8], "little") if s else None
            return None
        if t.phase == "initiate":
            return self.complete(t, f) if t.expedited else None
        if d0 >> 4 & 1 != t.toggle:
            self.bad(f, f"toggle bit {d0 >> 4 & 1} in a segment response of the {t.name()}, expected {t.toggle}")
        t.toggle ^= 1
        if t.upload:
            t.data += f.data[1 : 8 - (d0 >> 1 & 7)]
            return self.complete(t, f) if d0 & 1 else None
        return self.complete(t, f) if t.last_segment else None

    def complete(self, t, f):
        self.boot.pending.pop(t.node, None)
        if t.abort is not None:
            return self.on_abort(t, f)
        if t.size is not None and t.size != len(t.data):
            self.bad(f, f"the {t.name()} moved {len(t.data)} bytes, its initiate frame announced {t.size}")
        self.counts["uploads" if t.upload else "downloads"] += 1
        self.counts["segmented"] += t.segmented
        self.boot.done[t.node].add((t.index, t.sub, "u" if t.upload else "d"))
        return self.on_upload(t, t.first) if t.upload else self.on_download(t, t.first)  # the request broke the order

    def on_abort(self, t, f):
        code, by_rig = t.abort
        b, key = self.boot, (t.node, t.index)
        who = "the rig (its SDO timeout)" if by_rig else f"node {t.node}"
        if b.stopped_by is not None and by_rig:
            return  # the rig cancelling a transfer under way once its boot stopped
        if b.stopped_by is None:
            b.stopped_by = f"node {t.node}'s {t.index:04X}h:{t.sub:02X} ({f})"
        if key in self.expect_abort:
            self.counts["expected_aborts"] += 1
            self.aborts_seen.add(key)
        else:
            self.bad(f, f"SDO abort 0x{code:08X} by {who} of the {t.name()} (not expected: --expect-abort)")

    # ---- what the configuration writes, in CiA 301's and CiA 402's order ----------------------
    def on_upload(self, t, f):
        b, key = self.boot, (t.index, t.sub)
        if key in IDENTITY:
            b.identity[t.node].add(key)
            if key == (0x1000, 0):
                b.profile[t.node] = t.value() & 0xFFFF
        if t.node == self.drive and t.index == MODES_DISPLAY:
            if not b.mode_written:
                self.bad(f, "the drive's 6061h upload before its 6060h = 10 download (CiA 402: mode before enabling)")
            elif t.value() & 0xFF != CYCLIC_SYNC_TORQUE:
                self.bad(f, f"the drive's 6061h reads {t.value() & 0xFF}, expected {CYCLIC_SYNC_TORQUE}")

    def on_download(self, t, f):
        b, v = self.boot, t.value()
        lacking = [f"{i:04X}h:{s:02X}" for i, s in IDENTITY if (i, s) not in b.identity[t.node]]
        if lacking:
            self.once(("identity", t.node), f, f"SDO download to node {t.node} before its identity uploads "
                                                     f"({', '.join(lacking)} not yet read)")
        if TPDO_COMM <= t.index < TPDO_COMM + 0x200 or RPDO_COMM <= t.index < RPDO_COMM + 0x200:
            self.on_pdo_comm(t, f, v)
        elif TPDO_COMM + MAPPING_OFFSET <= t.index < TPDO_COMM + 0x400 or \
                RPDO_COMM + MAPPING_OFFSET <= t.index < RPDO_COMM + 0x400:
            self.on_pdo_mapping(t, f, v)
        elif t.node == self.drive and t.index == MODES_OF_OPERATION:
            if v & 0xFF != CYCLIC_SYNC_TORQUE:
                self.bad(f, f"the drive's 6060h = {v & 0xFF}, docs/can.md says {CYCLIC_SYNC_TORQUE} (cyclic synchronous torque)")
            b.mode_written = True

    def on_pdo_comm(self, t, f, v):
        st = self.boot.pdo.setdefault((t.node, t.index), dict(invalid=False, cob=None, count0=False, entries=set(),
                                                              count=None, touched=False, remapped=False))
        if t.sub == 2 and v & 0xFF != 1:
            self.bad(f, f"{t.index:04X}h:02 transmission type {v & 0xFF}, docs/can.md says 1 (synchronous, every SYNC)")
        if t.sub != 1:
            return
        if v & COB_INVALID:
            st.update(invalid=True, cob=v & ~COB_INVALID, count0=False, entries=set(), count=None, touched=False)
            return
        if st["invalid"]:
            if st["touched"] and st["count"] is None:
                self.bad(f, f"{t.index:04X}h made valid while its mapping's count is still 0")
            if v != st["cob"]:
                self.bad(f, f"{t.index:04X}h made valid with COB-ID 0x{v:X}, it was made invalid as 0x{st['cob']:X}")
            st["invalid"] = False
            if st["touched"]:
                st["remapped"] = True
                self.counts["pdos_remapped"] += 1

    def on_pdo_mapping(self, t, f, v):
        comm = t.index - MAPPING_OFFSET
        st = self.boot.pdo.get((t.node, comm))
        if st is None or not st["invalid"]:
            return self.once(("valid", t.node, comm), f, f"write to {t.index:04X}h:{t.sub:02X} while {comm:04X}h's PDO "
                                                     f"is valid (CiA 301: make it invalid, bit 31 of {comm:04X}h:01, first)")
        st["touched"] = True
        if t.sub != 0:
            if not st["count0"] or st["count"] is not None:
                self.once(("entry", t.node, comm), f, f"mapping entry {t.index:04X}h:{t.sub:02X} written while "
                                                      f"{t.index:04X}h:00 is not 0")
            st["entries"].add(t.sub)
            return None
        k = v & 0xFF
        if k == 0:
            st.update(count0=True, entries=set(), count=None)
        elif not st["count0"]:
            self.bad(f, f"{t.index:04X}h:00 = {k} without {t.index:04X}h:00 = 0 before the entries")
        elif st["entries"] != set(range(1, k + 1)):
            self.bad(f, f"{t.index:04X}h:00 = {k} but the entries written are {sorted(st['entries'])}")
        else:
            st["count"] = k
        return None


def check(frames, nodes, drive, expect_abort):
    c = Checker(nodes, drive, expect_abort)
    for f in frames:
        c.feed(f)
    c.finish()
    return c


DEVICE_NAMES = {"linear": 1, "rotary": 2, "loadcell": 3, "drive": 4}  # heave-sim --fault's names, default node ids


def parse_abort(text):
    try:
        node, index = text.split(":")
        return DEVICE_NAMES[node] if node in DEVICE_NAMES else int(node, 0), int(index, 16)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected NODE:INDEX, e.g. 3:1A00 or loadcell:1A00 "
                                         "(node id or heave-sim's device name, object index in hex)")


def parse_nodes(text):
    try:
        nodes = sorted({int(x, 0) for x in text.split(",")})
    except ValueError:
        nodes = []
    if not nodes or not all(1 <= n <= 127 for n in nodes):
        raise argparse.ArgumentTypeError(f"{text!r}: expected node ids 1..127, comma-separated, e.g. 1,2,3,4")
    return nodes


# ---- --self-test: a generator of one correct boot and broken ones --------------------------------
def sdo_download(node, index, sub, value, size):
    cmd = 0x23 | (4 - size) << 2  # initiate download, expedited, size indicated
    return [(SDO_RX + node, bytes([cmd, index & 0xFF, index >> 8, sub]) + value.to_bytes(4, "little")),
            (SDO_TX + node, bytes([0x60, index & 0xFF, index >> 8, sub, 0, 0, 0, 0]))]


def sdo_upload(node, index, sub, value, size, segmented=False, bad_toggle=False):
    head = bytes([0x40, index & 0xFF, index >> 8, sub, 0, 0, 0, 0])
    if not segmented:
        return [(SDO_RX + node, head), (SDO_TX + node, bytes([0x43 | (4 - size) << 2]) + head[1:4]
                                        + value.to_bytes(4, "little"))]
    data = value.to_bytes(size, "little")  # split in segments of 3 and the rest: two segments
    out = [(SDO_RX + node, head), (SDO_TX + node, bytes([0x41]) + head[1:4] + size.to_bytes(4, "little"))]
    for toggle, (chunk, last) in enumerate(((data[:3], 0), (data[3:], 1))):
        t = toggle ^ (bad_toggle and toggle == 1)
        out += [(SDO_RX + node, bytes([0x60 | toggle << 4, 0, 0, 0, 0, 0, 0, 0])),
                (SDO_TX + node, bytes([t << 4 | (7 - len(chunk)) << 1 | last]) + chunk.ljust(7, b"\0"))]
    return out


def pdo_config(node, comm, cob, entries, bad):
    mapping, k = comm + MAPPING_OFFSET, len(entries)
    steps = [] if "no_invalidate" in bad else [sdo_download(node, comm, 1, cob | COB_INVALID, 4)]
    steps += [] if "no_count0" in bad else [sdo_download(node, mapping, 0, 0, 1)]
    steps += [sdo_download(node, mapping, i + 1, e, 4) for i, e in enumerate(entries)]
    steps += [sdo_download(node, mapping, 0, 1 if "count_wrong" in bad else k, 1),
              sdo_download(node, comm, 2, 0xFF if "tt255" in bad else 1, 1), sdo_download(node, comm, 1, cob, 4)]
    return steps


SELF_DEVICES = {1: (0x00030196, [(0x1800, 0x181, [0x60040020, 0x65030010])]),
                2: (0x00020196, [(0x1800, 0x182, [0x60040020, 0x65030010])]),
                3: (0x00000194, [(0x1800, 0x183, [0x91300120, 0x61500108])]),
                4: (0x00020192, [(0x1800, 0x184, [0x60410010, 0x60770010, 0x60780010, 0x603F0010]),
                                 (0x1801, 0x284, [0x60640020, 0x606C0020]), (0x1400, 0x204, [0x60400010, 0x60710010])])}


def node_transfers(node, bad):
    dtype, pdos = SELF_DEVICES[node]
    b = lambda n, flag: {flag} & bad if node == n else set()  # noqa: E731 (a flag that breaks node n only)
    steps = [sdo_upload(node, 0x1000, 0, dtype, 4), sdo_upload(node, 0x1018, 1, 0x48454156, 4, segmented=node == 1,
                                                               bad_toggle=bool(b(1, "bad_toggle"))),
             sdo_upload(node, 0x1018, 2, node, 4)]
    steps += [sdo_upload(node, 0x6501, 0, 1000 if node == 1 else 5000, 4)] if node in (1, 2) else []
    steps += [sdo_download(node, 0x1017, 0, 100, 2)]
    if b(1, "download_first"):
        steps.insert(0, steps.pop())
    if b(1, "unused_pdo"):  # a TPDO rig.toml leaves out: made invalid, nothing mapped, left so
        steps += [sdo_download(1, 0x1801, 1, COB_INVALID | 0x281, 4), sdo_download(1, 0x1A01, 0, 0, 1)]
    if b(1, "half_mapped"):  # mapped but never made valid again
        steps += [sdo_download(1, 0x1801, 1, COB_INVALID | 0x281, 4), sdo_download(1, 0x1A01, 0, 0, 1),
                  sdo_download(1, 0x1A01, 1, 0x60040020, 4), sdo_download(1, 0x1A01, 0, 1, 1)]
    for comm, cob, entries in pdos:
        steps += pdo_config(node, comm, cob, entries, b(2, "no_invalidate") | b(3, "no_count0") | b(3, "count_wrong")
                            | b(1, "tt255") if comm == 0x1800 else set())
    if node == 4:
        mode = [sdo_download(4, 0x6060, 0, 10, 1), sdo_upload(4, 0x6061, 0, 10, 1)]
        steps += [sdo_download(4, 0x6076, 0, 100, 4), sdo_download(4, 0x6075, 0, 1000, 4)]
        steps += mode[::-1] if "display_first" in bad else mode
        if "overlap" in bad:  # two requests to the drive before the first response
            steps[0:2] = [[steps[0][0], steps[1][0], steps[0][1], steps[1][1]]]
    if node == 3 and "abort" in bad:  # 1A00h:01 refused: the boot stops for this node
        i = next(i for i, st in enumerate(steps) if st[0][1][1:4] == bytes([0x00, 0x1A, 0x01]))
        steps[i:] = [[steps[i][0], (SDO_TX + 3, bytes([0x80, 0x00, 0x1A, 0x01]) + (0x06090030).to_bytes(4, "little"))]]
    flat = [f for st in steps for f in st]
    return flat[:-1] if node == 1 and "drop_response" in bad else flat


def ticks(bad, n=30):
    out, sw = [], 0x0040
    state_of = {0x0000: 0x0040, CW_SHUTDOWN: 0x0021, CW_SWITCH_ON: 0x0023, CW_ENABLE: 0x0027}
    for k in range(n):
        cw = 0x0000 if k < 5 else CW_SHUTDOWN if k < 8 else CW_SWITCH_ON if k < 11 else CW_ENABLE
        if "walk_skip" in bad and cw == CW_SWITCH_ON:
            cw = CW_ENABLE
        torque = 50 if k >= (9 if "torque_early" in bad else 14) else 0
        out += [(SYNC, bytes([k % 240 + 1]))]
        out += [(0x181, bytes(6)), (0x182, bytes(6)), (0x183, bytes(5)), (0x184, sw.to_bytes(2, "little") + bytes(6)),
                (0x284, bytes(8)), (0x204, cw.to_bytes(2, "little") + torque.to_bytes(2, "little", signed=True))]
        sw = state_of[cw]  # the drive's next statusword follows this controlword
    return out


def stop_at_abort(sdo):
    """The rig's frames once its boot stopped: no new request, only the answers to those under way."""
    i = next(i for i, (cob, data) in enumerate(sdo) if SDO_TX < cob < SDO_TX + 128 and data[0] >> 5 == 4)
    open_nodes = set()
    for cob, _ in sdo[:i]:
        if cob & ~0x7F == SDO_RX:
            open_nodes.add(cob & 0x7F)
        else:
            open_nodes.discard(cob & 0x7F)
    kept = []
    for cob, data in sdo[i + 1:]:
        if cob & ~0x7F == SDO_TX and cob & 0x7F in open_nodes:
            open_nodes.discard(cob & 0x7F)
            kept.append((cob, data))
    return sdo[: i + 1] + kept


def generate(bad):
    per_node = {n: node_transfers(n, bad) for n in SELF_DEVICES}
    sdo = []
    while any(per_node.values()):  # the four nodes in parallel: their frames interleaved
        for n in SELF_DEVICES:
            if per_node[n]:
                sdo.append(per_node[n].pop(0))
    reset = (NMT, bytes([NMT_RESET_COMM, 0]))
    bootups = [(HEARTBEAT + n, b"\0") for n in SELF_DEVICES if not (n == 2 and "late_bootup" in bad)]
    log = ([(SYNC, b"\1")] if "sync_first" in bad else []) + [reset, (HEARTBEAT + 1, b"\0"), reset] + bootups
    if "no_bootups" in bad:
        return [reset, reset, reset]
    if "late_bootup" in bad:
        sdo.insert(6, (HEARTBEAT + 2, b"\0"))
    if "early_start" in bad:
        sdo.insert(len(sdo) // 2, (NMT, bytes([NMT_START, 1])))
    if "abort" in bad and "abort_continue" not in bad:
        sdo = stop_at_abort(sdo)
    log += sdo
    if "abort" in bad and "start_after_abort" not in bad:
        return log
    log += [(SYNC, b"\1")] if "sync_before_start" in bad else []
    order = [2, 1, 3, 4] if "start_order" in bad else ([n for n in SELF_DEVICES if not (n == 1 and "early_start" in bad)])
    log += [(NMT, bytes([NMT_START, n])) for n in order] + [(HEARTBEAT + n, b"\5") for n in SELF_DEVICES]
    return log + ticks(bad) + ([reset] if "reset_at_exit" in bad else [])


SELF_CASES = [  # (flags, --expect-abort, accepted?, a phrase the rejection must hold)
    (set(), [], True, ""),
    ({"abort"}, [(3, 0x1A00)], True, ""),
    ({"unused_pdo"}, [], True, ""),
    ({"half_mapped"}, [], False, "1801h still invalid"),
    ({"abort"}, [], False, "SDO abort 0x06090030 by node 3"),
    ({"abort", "start_after_abort"}, [(3, 0x1A00)], False, "NMT start after the boot stopped"),
    ({"abort", "abort_continue"}, [(3, 0x1A00)], False, "after the boot stopped at the abort"),
    (set(), [(3, 0x1A00)], False, "no SDO abort of node 3"),
    ({"reset_at_exit"}, [], True, ""),
    ({"no_bootups"}, [], False, "no boot got as far as SDO"),
    ({"sync_first"}, [], False, "first frame is not NMT reset"),
    ({"late_bootup"}, [], False, "before its boot-up heartbeat"),
    ({"download_first"}, [], False, "before its identity uploads"),
    ({"no_invalidate"}, [], False, "while 1800h's PDO is valid"),
    ({"no_count0"}, [], False, "without 1A00h:00 = 0"),
    ({"count_wrong"}, [], False, "1A00h:00 = 1 but the entries written are [1, 2]"),
    ({"tt255"}, [], False, "transmission type 255"),
    ({"display_first"}, [], False, "6061h upload before its 6060h = 10"),
    ({"drop_response"}, [], False, "never answered"),
    ({"overlap"}, [], False, "second SDO request to node 4"),
    ({"bad_toggle"}, [], False, "toggle bit 0 in a segment response"),
    ({"early_start"}, [], False, "NMT start before every node's configuration finished"),
    ({"start_order"}, [], False, "not in node id order"),
    ({"sync_before_start"}, [], False, "SYNC before every node's NMT start"),
    ({"walk_skip"}, [], False, "controlword 0x000F after 0x0006"),
    ({"torque_early"}, [], False, "before the drive's statusword reported Operation enabled"),
]


def self_test():
    import os
    import tempfile

    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        for i, (flags, aborts, ok, phrase) in enumerate(SELF_CASES):
            path = os.path.join(tmp, f"case{i}.log")
            with open(path, "w") as f:
                for j, (cob, data) in enumerate(generate(flags)):
                    f.write(f"({1766000000 + j * 1e-4:.6f}) heave {cob:03X}#{data.hex().upper()}\n")
            c = check(read_log(path), [1, 2, 3, 4], 4, aborts)
            right = (not c.problems) if ok else any(phrase in p for p in c.problems)
            failures += not right
            verdict = "accepted" if not c.problems else "rejected"
            wanted = f"rejected naming '{phrase}'" if phrase else "accepted"
            print(f"check_boot_order --self-test: {'ok  ' if right else 'FAIL'} {sorted(flags) or 'correct boot'}"
                  f"{' --expect-abort 3:1A00' if aborts else ''}: {verdict}"
                  + ("" if right else f" (expected {wanted}; got {c.problems[:3]})"))
            if ok and right and not flags:
                print(f"  the correct boot: {c.counts}")
    print(f"check_boot_order --self-test: {len(SELF_CASES) - failures} of {len(SELF_CASES)} cases as expected")
    return 1 if failures else 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("log", nargs="?", help="a candump -l file written by heave-rig --candump")
    ap.add_argument("--nodes", type=parse_nodes, default=[1, 2, 3, 4], help="the configured node ids (1,2,3,4)")
    ap.add_argument("--drive", type=int, default=4, help="the drive's node id (4)")
    ap.add_argument("--expect-abort", type=parse_abort, action="append", default=[], metavar="NODE:INDEX",
                    help="an SDO abort the boot must hit and stop at (a heave-sim sdo-abort fault)")
    ap.add_argument("--self-test", action="store_true", help="check the checker on generated logs")
    a = ap.parse_args(argv)
    if a.self_test:
        return self_test()
    if a.log is None:
        ap.error("a LOG (or --self-test) is required")
    if a.drive not in a.nodes:
        ap.error(f"--drive {a.drive} is not one of --nodes {a.nodes}")
    try:
        frames = read_log(a.log)
    except (OSError, ValueError) as e:
        print(f"check_boot_order: {e}", file=sys.stderr)
        return 1
    c = check(frames, a.nodes, a.drive, a.expect_abort)
    for p in c.problems[:20]:
        print(f"check_boot_order: {a.log}: {p}", file=sys.stderr)
    if len(c.problems) > 20:
        print(f"check_boot_order: ... and {len(c.problems) - 20} more", file=sys.stderr)
    walk = " -> ".join(f"0x{x:04X}" for x in c.boot.walk) if c.boot and c.boot.walk else "none"
    print(f"check_boot_order: {a.log}: " + ", ".join(f"{v} {k.replace('_', ' ')}" for k, v in c.counts.items())
          + f"; first controlwords {walk}; {len(c.problems)} problems")
    return 1 if c.problems else 0


if __name__ == "__main__":
    sys.exit(main())
