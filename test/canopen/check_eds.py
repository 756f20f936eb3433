#!/usr/bin/env python3
"""Checks sim/eds/*.eds (CiA 306 INI files, one per device heave-sim emulates) against the protocol of
docs/can.md, read with configparser:
  - the file's sections: [FileInfo], [DeviceInfo] (vendor, product, 1 Mbit/s, NrOfRXPDO/NrOfTXPDO),
    [MandatoryObjects], [OptionalObjects], [ManufacturerObjects], each list matching the object sections;
  - every object of docs/can.md's node and PDO tables present, with its DataType and a valid
    ObjectType / AccessType / SubNumber;
  - device type (1000h) and identity (1018h) as in the node table, heartbeat producer time 100 ms;
  - every PDO's COB-ID ($NODEID+0x180 ...; the drive's TPDO2 powers on invalid, bit 31 set) and
    transmission type 1, its mapping (1Axxh/16xxh) equal
    to the default mapping, every mapped object present with PDOMapping=1, as wide as mapped, readable
    (TPDO) or writable (RPDO), the mapped bits filling the PDO's DLC;
  - with --dbc: common/heave.dbc (read with python3-canmatrix) lays each PDO out as the EDS maps it:
    the same COB-ID and DLC, signals tiling each mapped object's bits exactly, a whole-object signal
    signed where the object's DataType is; NMT, SYNC (1..240), EMCY, SDO and heartbeat frames sized
    as CiA 301 says.
Usage: check_eds.py EDS_DIR [--dbc DBC]. Exit 0 pass, 1 fail (each problem named by file and section).
"""
import argparse
import configparser
import os
import re
import sys

VENDOR_ID = 0x48454156  # "HEAV" (docs/can.md, node table)
REVISION = 0x00010000
HEARTBEAT_MS = 100  # 1017h as heave-sim powers on (the rig writes rig.toml's heartbeat_ms)
COB_INVALID = 0x80000000
U8, U16, U32, I8, I16, I32 = 0x0005, 0x0006, 0x0007, 0x0002, 0x0003, 0x0004
BITS = {0x0001: 1, I8: 8, I16: 16, I32: 32, U8: 8, U16: 16, U32: 32, 0x0008: 32}
OBJECT_TYPES = {0x7: "VAR", 0x8: "ARRAY", 0x9: "RECORD"}
ACCESS_TYPES = {"ro", "wo", "rw", "rwr", "rww", "const"}
READABLE = {"ro", "rw", "rwr", "rww", "const"}
WRITABLE = {"wo", "rw", "rww"}

# The profile objects each device must hold: (index, sub) -> DataType (docs/can.md).
ENCODER = {(0x6004, 0): None, (0x6501, 0): U32, (0x6503, 0): U16}  # 6004h: I32 linear, U32 rotary
PROFILE = {
    "linear_encoder": {**ENCODER, (0x6004, 0): I32},
    "rotary_encoder": {**ENCODER, (0x6004, 0): U32},
    "load_cell": {(0x9130, 0): U8, (0x9130, 1): I32, (0x6150, 0): U8, (0x6150, 1): U8},
    "drive": {(0x6040, 0): U16, (0x6041, 0): U16, (0x603F, 0): U16, (0x6060, 0): I8, (0x6061, 0): I8,
              (0x6064, 0): I32, (0x606C, 0): I32, (0x6071, 0): I16, (0x6075, 0): U32, (0x6076, 0): U32,
              (0x6077, 0): I16, (0x6078, 0): I16},
}
# Default mapping (docs/can.md, PDO table): (COB-ID, DLC, [(index, sub, bits)]), TPDOs then RPDOs; the
# COB-ID's bit 31 set where heave-sim powers the PDO on invalid (the drive's TPDO2: the rig enables it).
DEVICES = {
    "linear_encoder": dict(node=1, product=1, device_type=0x00030196,
                           tpdo=[(0x180, 6, [(0x6004, 0, 32), (0x6503, 0, 16)])], rpdo=[]),
    "rotary_encoder": dict(node=2, product=2, device_type=0x00020196,
                           tpdo=[(0x180, 6, [(0x6004, 0, 32), (0x6503, 0, 16)])], rpdo=[]),
    "load_cell": dict(node=3, product=3, device_type=0x00000194,
                      tpdo=[(0x180, 5, [(0x9130, 1, 32), (0x6150, 1, 8)])], rpdo=[]),
    "drive": dict(node=4, product=4, device_type=0x00020192,
                  tpdo=[(0x180, 8, [(0x6041, 0, 16), (0x6077, 0, 16), (0x6078, 0, 16), (0x603F, 0, 16)]),
                        (COB_INVALID | 0x280, 8, [(0x6064, 0, 32), (0x606C, 0, 32)])],
                  rpdo=[(0x200, 4, [(0x6040, 0, 16), (0x6071, 0, 16)])]),
}
COMMUNICATION = {(0x1000, 0): U32, (0x1001, 0): U8, (0x1017, 0): U16, (0x1018, 0): U8, (0x1018, 1): U32,
                 (0x1018, 2): U32, (0x1018, 3): U32, (0x1018, 4): U32}
SECTION = re.compile(r"^([0-9A-F]{4})(?:sub([0-9A-F]{1,2}))?$")


def number(text, node_id=None):
    """An EDS value: decimal, 0x hex, octal 0..., or $NODEID+value."""
    t = text.strip()
    offset = 0
    if t.upper().startswith("$NODEID"):
        if node_id is None:
            raise ValueError(f"{t!r}: $NODEID where a plain number is expected")
        offset, t = node_id, t[len("$NODEID"):].lstrip("+").strip()
    if len(t) > 1 and t[0] == "0" and t.isdigit():
        return offset + int(t, 8)  # CiA 306: a leading 0 is octal
    return offset + int(t, 0)


class Eds:
    def __init__(self, path, node_id):
        self.name = os.path.basename(path)
        self.node_id = node_id
        self.ini = configparser.ConfigParser(interpolation=None, strict=True)  # keys case-insensitive, as CiA 306's
        with open(path, encoding="ascii") as f:
            self.ini.read_file(f)
        self.problems = []

    def bad(self, section, text):
        self.problems.append(f"{self.name} [{section}]: {text}")

    def section_of(self, index, sub):
        plain = f"{index:04X}"
        if sub == 0 and self.ini.has_section(plain) and number(self.ini.get(plain, "ObjectType", fallback="0x7")) == 0x7:
            return plain  # a VAR: the object's own section is its sub 0
        name = f"{index:04X}sub{sub:X}"
        return name if self.ini.has_section(name) else None

    def get(self, index, sub, key, node_id=False):
        s = self.section_of(index, sub)
        if s is None or not self.ini.has_option(s, key):
            return None
        v = self.ini.get(s, key)
        return number(v, self.node_id if node_id else None) if key in ("DefaultValue", "DataType", "PDOMapping") else v


def object_sections(eds):
    """{index: {sub or None: section}} of every object section in the file."""
    out = {}
    for s in eds.ini.sections():
        m = SECTION.match(s)
        if m:
            out.setdefault(int(m[1], 16), {})[None if m[2] is None else int(m[2], 16)] = s
    return out


def check_lists(eds, objects):
    listed = set()
    for s in ("MandatoryObjects", "OptionalObjects", "ManufacturerObjects"):
        if not eds.ini.has_section(s):
            eds.bad(s, "missing")
            continue
        n = int(eds.ini.get(s, "SupportedObjects", fallback="-1"), 0)
        entries = [number(eds.ini.get(s, str(i))) for i in range(1, n + 1) if eds.ini.has_option(s, str(i))]
        if n < 0 or len(entries) != n:
            eds.bad(s, f"SupportedObjects={n} but {len(entries)} entries 1..{n}")
        for x in entries:
            lo_hi = {"MandatoryObjects": (0x1000, 0x1FFF), "ManufacturerObjects": (0x2000, 0x5FFF)}.get(s)
            if lo_hi and not lo_hi[0] <= x <= lo_hi[1] or s == "OptionalObjects" and 0x2000 <= x <= 0x5FFF:
                eds.bad(s, f"0x{x:04X} does not belong to this list (CiA 306)")
        listed |= set(entries)
    for x in sorted(set(objects) ^ listed):
        eds.bad(f"{x:04X}", "an object section not in the object lists" if x in objects else "listed but no section")
    for x in (0x1000, 0x1001, 0x1018):
        if eds.ini.has_section("MandatoryObjects") and x not in [
                number(v) for k, v in eds.ini.items("MandatoryObjects") if k.lower() != "supportedobjects"]:
            eds.bad("MandatoryObjects", f"0x{x:04X} missing (CiA 301 mandatory)")


def check_object_types(eds, objects):
    for index, subs in objects.items():
        top = subs.get(None)
        if top is None:
            eds.bad(f"{index:04X}", "sub-sections without the object's own section")
            continue
        ot = number(eds.ini.get(top, "ObjectType", fallback="0x7"))
        if ot not in OBJECT_TYPES:
            eds.bad(top, f"ObjectType 0x{ot:X}, expected 0x7 VAR, 0x8 ARRAY or 0x9 RECORD")
            continue
        vars_ = [subs[None]] if ot == 0x7 else [s for k, s in subs.items() if k is not None]
        if ot != 0x7:
            n = int(eds.ini.get(top, "SubNumber", fallback="-1"), 0)
            if n != len(vars_) or 0 not in subs:
                eds.bad(top, f"SubNumber={n} but {len(vars_)} sub-sections (sub 0 {'present' if 0 in subs else 'missing'})")
        for s in vars_:
            for key in ("ParameterName", "DataType", "AccessType", "DefaultValue", "PDOMapping"):
                if not eds.ini.has_option(s, key):
                    eds.bad(s, f"no {key}")
            dt = number(eds.ini.get(s, "DataType", fallback="0"))
            if dt not in BITS:
                eds.bad(s, f"DataType 0x{dt:04X} is not a CiA 301 basic type this file may use")
            acc = eds.ini.get(s, "AccessType", fallback="").lower()
            if acc not in ACCESS_TYPES:
                eds.bad(s, f"AccessType {acc!r}, expected one of {sorted(ACCESS_TYPES)}")
            if eds.ini.get(s, "PDOMapping", fallback="0") not in ("0", "1"):
                eds.bad(s, f"PDOMapping={eds.ini.get(s, 'PDOMapping')}, expected 0 or 1")
            try:
                number(eds.ini.get(s, "DefaultValue", fallback="0"), eds.node_id)
            except ValueError as e:
                eds.bad(s, f"DefaultValue is not a number: {e}")


def check_expected(eds, dev, expected):
    for (index, sub), dt in sorted(expected.items()):
        got = eds.get(index, sub, "DataType")
        if got is None:
            eds.bad(f"{index:04X}sub{sub}", "missing (docs/can.md names it)")
        elif got != dt:
            eds.bad(f"{index:04X}sub{sub}", f"DataType 0x{got:04X}, expected 0x{dt:04X}")
    for (index, sub), want in (((0x1000, 0), dev["device_type"]), ((0x1018, 1), VENDOR_ID),
                               ((0x1018, 2), dev["product"]), ((0x1018, 3), REVISION), ((0x1018, 0), 4),
                               ((0x1018, 4), dev["node"]), ((0x1017, 0), HEARTBEAT_MS)):
        got = eds.get(index, sub, "DefaultValue")
        if got is not None and got != want:
            eds.bad(f"{index:04X}sub{sub}", f"DefaultValue 0x{got:X}, expected 0x{want:X}")
    info = "DeviceInfo"
    if not eds.ini.has_section(info) or not eds.ini.has_section("FileInfo"):
        eds.bad(info, "[FileInfo] or [DeviceInfo] missing")
        return
    for key, want in (("VendorNumber", VENDOR_ID), ("ProductNumber", dev["product"]), ("RevisionNumber", REVISION),
                      ("BaudRate_1000", 1), ("NrOfTXPDO", len(dev["tpdo"])), ("NrOfRXPDO", len(dev["rpdo"]))):
        got = eds.ini.get(info, key, fallback=None)
        if got is None or number(got) != want:
            eds.bad(info, f"{key}={got}, expected {want}")


def check_pdo(eds, comm, mapping, cob_base, dlc, entries, rx):
    kind = "RPDO" if rx else "TPDO"
    cob = eds.get(comm, 1, "DefaultValue", node_id=True)
    if cob != cob_base + eds.node_id:
        eds.bad(f"{comm:04X}sub1", f"COB-ID {cob if cob is None else hex(cob)}, expected $NODEID+0x{cob_base:X} = "
                f"0x{cob_base + eds.node_id:X} ({'invalid' if cob_base & COB_INVALID else 'valid'} at power-on)")
    if eds.get(comm, 2, "DefaultValue") != 1:
        eds.bad(f"{comm:04X}sub2", "transmission type is not 1 (synchronous, every SYNC)")
    if eds.get(mapping, 0, "DefaultValue") != len(entries):
        eds.bad(f"{mapping:04X}sub0", f"{eds.get(mapping, 0, 'DefaultValue')} mapped objects, expected {len(entries)}")
    bits_total = 0
    for k, (index, sub, bits) in enumerate(entries, start=1):
        got = eds.get(mapping, k, "DefaultValue")
        want = index << 16 | sub << 8 | bits
        if got != want:
            eds.bad(f"{mapping:04X}sub{k}", f"{kind} entry {got if got is None else f'0x{got:08X}'}, expected 0x{want:08X}")
        s = eds.section_of(index, sub)
        if s is None:
            eds.bad(f"{mapping:04X}sub{k}", f"maps 0x{index:04X}:{sub:02X}, which the file does not hold")
            continue
        if eds.get(index, sub, "PDOMapping") != 1:
            eds.bad(s, f"mapped in {kind} 0x{mapping:04X} but PDOMapping is not 1")
        if BITS.get(eds.get(index, sub, "DataType")) != bits:
            eds.bad(s, f"mapped with {bits} bits, its DataType is {BITS.get(eds.get(index, sub, 'DataType'))} bits")
        acc = eds.ini.get(s, "AccessType", fallback="").lower()
        if acc not in (WRITABLE if rx else READABLE):
            eds.bad(s, f"AccessType {acc} cannot be mapped into an {kind}")
        bits_total += bits
    if bits_total != 8 * dlc:
        eds.bad(f"{mapping:04X}", f"maps {bits_total} bits, the {kind} is {dlc} bytes (docs/can.md)")
    # Entries past the mapped count hold 0 (nothing a reader could take for a mapping).
    for k in range(len(entries) + 1, 9):
        v = eds.get(mapping, k, "DefaultValue")
        if v not in (None, 0):
            eds.bad(f"{mapping:04X}sub{k}", f"0x{v:08X} past the mapped count")


def check_file(path, key):
    dev = DEVICES[key]
    eds = Eds(path, dev["node"])
    objects = object_sections(eds)
    check_lists(eds, objects)
    check_object_types(eds, objects)
    expected = {**COMMUNICATION, **PROFILE[key]}
    for n, _ in enumerate(dev["tpdo"]):
        expected.update({(0x1800 + n, 1): U32, (0x1800 + n, 2): U8, (0x1A00 + n, 0): U8})
    for n, _ in enumerate(dev["rpdo"]):
        expected.update({(0x1400 + n, 1): U32, (0x1400 + n, 2): U8, (0x1600 + n, 0): U8})
    expected = {k: v for k, v in expected.items() if v is not None}
    check_expected(eds, dev, expected)
    if 0x1019 in objects:
        eds.bad("1019", "the SYNC counter overflow value is the SYNC producer's (the rig's), not a device's")
    for n, (base, dlc, entries) in enumerate(dev["tpdo"]):
        check_pdo(eds, 0x1800 + n, 0x1A00 + n, base, dlc, entries, rx=False)
    for n, (base, dlc, entries) in enumerate(dev["rpdo"]):
        check_pdo(eds, 0x1400 + n, 0x1600 + n, base, dlc, entries, rx=True)
    for extra in [0x1800 + len(dev["tpdo"]), 0x1400 + len(dev["rpdo"])]:
        if extra in objects:
            eds.bad(f"{extra:04X}", "a PDO the device does not have (NrOfTXPDO/NrOfRXPDO, docs/can.md)")
    return eds.problems, sum(len(s) for s in objects.values())


def check_dbc(path):
    """The DBC against the default mapping above (the same table the EDS files are checked with)."""
    import logging

    logging.getLogger("canmatrix").setLevel(logging.ERROR)  # it warns of formats it lacks (ldf) on import
    import canmatrix.formats  # Debian's python3-canmatrix

    db = canmatrix.formats.loadp_flat(path)
    frames = {f.arbitration_id.id: f for f in db.frames}
    problems = []
    name = os.path.basename(path)
    sizes = {0x000: 2, 0x080: 1}
    for dev in DEVICES.values():
        n = dev["node"]
        sizes.update({0x080 + n: 8, 0x580 + n: 8, 0x600 + n: 8, 0x700 + n: 1})
    for cob, dlc in sorted(sizes.items()):
        f = frames.get(cob)
        if f is None or f.size != dlc:
            problems.append(f"{name}: 0x{cob:03X} {'missing' if f is None else f'has DLC {f.size}'}, CiA 301 says {dlc}")
    sync = frames.get(0x080)
    if sync is not None and [(float(s.min), float(s.max)) for s in sync.signals] != [(1.0, 240.0)]:
        problems.append(f"{name}: SYNC's counter is not one signal of range [1|240]")
    for key, dev in DEVICES.items():
        eds_types = {(i, s): t for (i, s), t in PROFILE[key].items()}
        for base, dlc, entries in dev["tpdo"] + dev["rpdo"]:
            cob = (base & ~COB_INVALID) + dev["node"]
            problems += check_dbc_pdo(name, frames.get(cob), cob, dlc, entries, eds_types)
    return problems, len(frames)


def check_dbc_pdo(name, frame, cob, dlc, entries, eds_types):
    if frame is None:
        return [f"{name}: no message 0x{cob:03X} for the PDO docs/can.md maps"]
    out = [] if frame.size == dlc else [f"{name}: {frame.name} has DLC {frame.size}, the mapping fills {dlc}"]
    signals = sorted((s.get_startbit(bit_numbering=1, start_little=True), s.size, s) for s in frame.signals)
    if any(not s.is_little_endian for _, _, s in signals):
        out.append(f"{name}: {frame.name} has a big-endian signal (CANopen is little-endian)")
    offset = 0
    for index, sub, bits in entries:
        inside = [(start, size, s) for start, size, s in signals if offset <= start < offset + bits]
        tiled, at = True, offset
        for start, size, _ in inside:
            tiled &= start == at
            at = start + size
        if not inside or not tiled or at != offset + bits:
            out.append(f"{name}: {frame.name}'s signals do not tile {index:04X}h:{sub:02X} at bits {offset}..{offset + bits - 1}")
        elif len(inside) == 1 and inside[0][2].is_signed != (eds_types.get((index, sub)) in (I8, I16, I32)):
            out.append(f"{name}: {frame.name}.{inside[0][2].name} signedness differs from {index:04X}h:{sub:02X}'s DataType")
        offset += bits
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("eds_dir", help="the directory of the EDS files (sim/eds)")
    ap.add_argument("--dbc", help="also check this DBC's PDO layouts against the mapping (common/heave.dbc)")
    a = ap.parse_args()
    problems = []
    if a.dbc:
        try:
            p, n = check_dbc(a.dbc)
        except Exception as e:  # canmatrix raises many kinds on a malformed file
            p, n = [f"{a.dbc}: canmatrix cannot read it: {e}"], 0
        problems += p
        print(f"check_eds: {os.path.basename(a.dbc)}: {n} messages, {len(p)} problems")
    found = sorted(f for f in os.listdir(a.eds_dir) if f.endswith(".eds"))
    for f in found:
        if f[:-4] not in DEVICES:
            problems.append(f"{f}: no such device in docs/can.md (expected {', '.join(k + '.eds' for k in DEVICES)})")
    for key in DEVICES:
        path = os.path.join(a.eds_dir, key + ".eds")
        if not os.path.exists(path):
            problems.append(f"{key}.eds: missing from {a.eds_dir}")
            continue
        try:
            p, n = check_file(path, key)
        except (configparser.Error, ValueError, UnicodeDecodeError) as e:
            p, n = [f"{key}.eds: cannot be read as a CiA 306 INI file: {e}"], 0
        problems += p
        print(f"check_eds: {key}.eds: {n} object sections, {len(p)} problems")
    for p in problems:
        print("check_eds:", p, file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
