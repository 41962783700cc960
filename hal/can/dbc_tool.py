#!/usr/bin/python3
"""Minimal DBC reader for hal/can/lonkar.dbc (cantools is not available on Debian 12 here).

  dbc_tool.py busload DBC [--max-pct 50]
      Bus load per system (node id = can_id >> 5) from the DBC alone: every message's
      worst-case stuffed length (47 + 8n + floor((34 + 8n - 1) / 4) bits, classical base
      frame) divided by its cycle time (GenMsgCycleTimeUs), on a 1 Mbit/s bus.
  dbc_tool.py decode DBC LOG
      Decode a candump -l / -L log against the DBC (scale, offset, signedness) and print one
      line per frame; exit 1 if a frame has an unknown id, a wrong DLC or a value outside the
      signal's [min|max].
"""
import re
import sys

SYSTEMS = {1: "robot", 2: "wing", 3: "uuv", 7: "fixture"}


class Signal:
    def __init__(self, name, start, length, signed, scale, offset, lo, hi, unit):
        self.name, self.start, self.length, self.signed = name, start, length, signed
        self.scale, self.offset, self.lo, self.hi, self.unit = scale, offset, lo, hi, unit

    def raw(self, data: bytes) -> int:
        w = int.from_bytes(data.ljust(8, b"\0"), "little")
        v = (w >> self.start) & ((1 << self.length) - 1)
        if self.signed and v >> (self.length - 1):
            v -= 1 << self.length
        return v

    def phys(self, data: bytes) -> float:
        return self.raw(data) * self.scale + self.offset


class Message:
    def __init__(self, mid, name, dlc, sender):
        self.id, self.name, self.dlc, self.sender = mid, name, dlc, sender
        self.signals = []
        self.cycle_us = 0


def parse(path):
    msgs = {}
    cur = None
    bo = re.compile(r"^BO_ (\d+) (\w+): (\d+) (\w+)")
    sg = re.compile(r'^\s*SG_ (\w+) : (\d+)\|(\d+)@1([+-]) \(([^,]+),([^)]+)\) \[([^|]+)\|([^\]]+)\] "([^"]*)"')
    cyc = re.compile(r'^BA_ "GenMsgCycleTimeUs" BO_ (\d+) (\d+);')
    cyc_ms = re.compile(r'^BA_ "GenMsgCycleTime" BO_ (\d+) (\d+);')
    for line in open(path, encoding="utf-8"):
        m = bo.match(line)
        if m:
            cur = Message(int(m[1]), m[2], int(m[3]), m[4])
            msgs[cur.id] = cur
            continue
        m = sg.match(line)
        if m and cur is not None:
            cur.signals.append(Signal(m[1], int(m[2]), int(m[3]), m[4] == "-", float(m[5]), float(m[6]),
                                      float(m[7]), float(m[8]), m[9]))
            continue
        m = cyc.match(line)
        if m:
            msgs[int(m[1])].cycle_us = int(m[2])
            continue
        m = cyc_ms.match(line)
        if m and msgs[int(m[1])].cycle_us == 0:
            msgs[int(m[1])].cycle_us = 1000 * int(m[2])
    return msgs


def worst_bits(dlc):
    return 47 + 8 * dlc + (34 + 8 * dlc - 1) // 4


def busload(msgs, bitrate=1e6):
    per = {}
    for m in msgs.values():
        if m.cycle_us <= 0:
            continue
        sysid = m.id >> 5
        bits_per_s = worst_bits(m.dlc) * 1e6 / m.cycle_us
        d = per.setdefault(sysid, {"bits_per_s": 0.0, "frames_per_s": 0.0, "msgs": []})
        d["bits_per_s"] += bits_per_s
        d["frames_per_s"] += 1e6 / m.cycle_us
        d["msgs"].append((m.name, m.dlc, m.cycle_us, worst_bits(m.dlc)))
    for d in per.values():
        d["load_pct"] = 100.0 * d["bits_per_s"] / bitrate
    return per


def parse_log_line(line):
    # candump -l: "(1700000000.000000) vcan0 123#DEADBEEF"; candump -L is the same format
    m = re.match(r"^\((\d+\.\d+)\)\s+(\S+)\s+([0-9A-Fa-f]+)#([0-9A-Fa-f]*)", line)
    if not m:
        return None
    return float(m[1]), m[2], int(m[3], 16), bytes.fromhex(m[4])


def decode_frame(msgs, cid, data):
    """(message, {signal: phys}, [problems])"""
    m = msgs.get(cid)
    if m is None:
        return None, {}, ["unknown id 0x%03X" % cid]
    probs = []
    if len(data) != m.dlc:
        probs.append("%s: DLC %d != %d" % (m.name, len(data), m.dlc))
        return m, {}, probs
    vals = {}
    for s in m.signals:
        v = s.phys(data)
        vals[s.name] = v
        if v < s.lo - 1e-9 * max(1.0, abs(s.lo)) or v > s.hi + 1e-9 * max(1.0, abs(s.hi)):
            probs.append("%s.%s = %g outside [%g, %g]" % (m.name, s.name, v, s.lo, s.hi))
    return m, vals, probs


def main(argv):
    if len(argv) < 3:
        print(__doc__)
        return 2
    msgs = parse(argv[2])
    if argv[1] == "busload":
        max_pct = 50.0
        i = 3
        while i < len(argv):
            if argv[i] == "--max-pct":
                max_pct = float(argv[i + 1])
                i += 2
            else:
                i += 1
        rc = 0
        print("%-8s %8s %10s %8s  %s" % ("system", "frames/s", "bits/s", "load %", "verdict (<= %.0f %% of 1 Mbit/s)" % max_pct))
        for sysid, d in sorted(per_items(busload(msgs))):
            name = SYSTEMS.get(sysid, str(sysid))
            ok = d["load_pct"] <= max_pct
            verdict = "ok" if ok else "OVER"
            if not ok:
                rc = 1
            print("%-8s %8.0f %10.0f %8.1f  %s" % (name, d["frames_per_s"], d["bits_per_s"], d["load_pct"], verdict))
            for (n, dlc, cyc, bits) in d["msgs"]:
                print("    %-14s dlc %d  every %6d us  %3d bits worst case" % (n, dlc, cyc, bits))
        return rc
    if argv[1] == "decode":
        bad = 0
        for line in open(argv[3], encoding="utf-8"):
            p = parse_log_line(line)
            if p is None:
                continue
            t, iface, cid, data = p
            m, vals, probs = decode_frame(msgs, cid, data)
            print("%.6f %s %-14s %s%s" % (t, iface, m.name if m else "0x%03X" % cid,
                                         " ".join("%s=%g" % kv for kv in vals.items()),
                                         ("  !! " + "; ".join(probs)) if probs else ""))
            bad += bool(probs)
        return 1 if bad else 0
    print(__doc__)
    return 2


def per_items(d):
    return d.items()


if __name__ == "__main__":
    sys.exit(main(sys.argv))
