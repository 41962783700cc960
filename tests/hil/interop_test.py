#!/usr/bin/python3
"""The outputs of one CAN run read by the field's own tools, not by this project's code.

One lockstep run of robot-vfc over the VM's vcan (`can_hil run robot-vfc --bus vm`) writes
can.log (candump -l text) and trace.csv (plant state and applied torque per period). Then:

  1. python-can: every line of can.log is read by can.io.CanutilsLogReader, one frame per line,
     and the frame it yields renders back to the line (id, data, microsecond timestamp); the
     whole file through can.LogReader gives the same frames.
  2. canmatrix: every frame decodes against hal/can/lonkar.dbc (id in the DBC, DLC equal to the
     message's, every signal within its [min|max]); the period structure holds (per period k:
     ROBOT_ENC, then ROBOT_SYNC with Period k and Counter k mod 16, then ROBOT_TORQUE with
     Counter k mod 16; the end-of-run SYNC carries Period 0x0FFFFFFF); and the decoded values
     equal the trace: ROBOT_TORQUE Tau1/Tau2 of period k == trace tau1/tau2 of row k (the plant
     applies the command of period k right after SYNC k and logs that row before advancing, so
     the torque of period k is in the same row, t = k dt), within half an LSB so a command
     1 LSB off is reported; ROBOT_ENC Enc1/Enc2 of period k == q1/q2 of row k quantised as the
     plant does (llround(q / (2 pi / kEncoderCountsPerRev)), the count per revolution read from
     hal/include/hal/units.hpp), exactly.
  3. can-utils in the CAN VM: canplayer replays can.log onto vcan1 while candump -L records
     vcan1; the recording has the same frames (ids, data) in the same order.
  4. tshark: the frames written as pcap with LINKTYPE_CAN_SOCKETCAN (227) by scapy's CAN layer
     and pcap writer, read back by tshark (-T fields -e can.id -e can.len -e data), give the
     same ids, lengths and data in the same order. scapy's own candump reader is not used: in
     Debian 12's scapy 2.5 it compares the hex string's length with 8 and so reads every frame
     of 5..8 bytes as CAN FD, which it then writes with an Ethernet link type.

  interop_test.py --can-hil EXE --vm-cache DIR --out DIR [--duration S] [--reuse]
  interop_test.py --out DIR --bites

--reuse checks an existing OUT_DIR again (no run, no VM). --bites proves each check can fail:
it copies the outputs of an earlier run, breaks one frame or value per copy (an unreadable line,
a torque 1 LSB off, an encoder 1 count off, a short frame, an unknown id, a replayed frame
changed or lost, a pcap record changed) and exits 0 only if the check in question reports
every break. Every child process is bounded by a timeout and killed with its process group.
"""
import argparse
import csv
import io
import logging
import math
import os
import re
import shutil
import signal
import struct
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.path.dirname(os.path.dirname(HERE))
DBC = os.path.join(SRC, "hal", "can", "lonkar.dbc")
UNITS_HPP = os.path.join(SRC, "hal", "include", "hal", "units.hpp")
RUN_VM = os.path.join(SRC, "sim_host", "vm", "run_vm.sh")
SCENARIO = "robot-vfc"
END_OF_RUN = 0x0FFFFFFF  # SYNC Period of the plant's end-of-run frame (sim_host/can/src/plant_bus.cpp)
REPLAY_IF = "vcan1"      # the replay's interface in the guest; the run itself used vcan0
LOG_RE = re.compile(r"^\((\d+)\.(\d{6})\) (\S+) ([0-9A-F]{3})#([0-9A-F]*)$")

RUN_TIMEOUT_S = 300   # the run in the VM: ~12-60 s under TCG
VM_TIMEOUT_S = 300    # the replay VM: boot + 0.5 s of frames
TSHARK_TIMEOUT_S = 120


def need_tools():
    # canmatrix warns at import about every format whose optional module is absent (xls, ldf...).
    logging.getLogger("canmatrix").setLevel(logging.ERROR)
    missing = []
    for mod in ("can", "canmatrix", "scapy"):
        try:
            __import__(mod)
        except ImportError:
            missing.append("python module %s (%s)" % (mod, sys.executable))
    for exe in ("candump", "canplayer", "tshark"):
        if shutil.which(exe) is None and not os.path.exists("/usr/bin/" + exe):
            missing.append(exe)
    if missing:
        print("interop: missing %s; toolchain/install-deps.sh installs them" % ", ".join(missing))
        sys.exit(1)


def tool(exe):
    return shutil.which(exe) or "/usr/bin/" + exe


def bounded(cmd, timeout, what, env=None, stdout=None):
    """Run cmd in its own process group; kill the group when it outlives `timeout`."""
    p = subprocess.Popen(cmd, env=env, stdout=stdout, stderr=subprocess.PIPE if stdout else None,
                         start_new_session=True, text=True)
    try:
        out, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        p.communicate()
        print("interop: %s did not finish within %d s; killed" % (what, timeout))
        return None, "", ""
    return p.returncode, out or "", err or ""


# ---- 1. python-can ------------------------------------------------------------------------
def check_read(log_path):
    """(frames, problems): every non-empty line through CanutilsLogReader on its own."""
    import can
    frames, probs = [], []
    lines = [ln.rstrip("\n") for ln in open(log_path, encoding="utf-8")]
    lines = [(i + 1, ln) for i, ln in enumerate(lines) if ln.strip()]
    for no, line in lines:
        try:
            got = list(can.CanutilsLogReader(io.StringIO(line + "\n")))
        except Exception as e:  # the reader's own parse error is the finding
            probs.append("line %d: python-can cannot read %r: %s: %s" % (no, line, type(e).__name__, e))
            continue
        if len(got) != 1:
            probs.append("line %d: python-can read %d frames from %r" % (no, len(got), line))
            continue
        m = got[0]
        back = "%03X#%s" % (m.arbitration_id, bytes(m.data).hex().upper())
        us = round(m.timestamp * 1e6)
        want = LOG_RE.match(line)
        if (m.is_extended_id or m.is_remote_frame or m.is_fd or m.is_error_frame or m.dlc != len(m.data)
                or want is None or back != "%s#%s" % (want[4], want[5])
                or us != int(want[1]) * 1000000 + int(want[2]) or m.channel != want[3]):
            probs.append("line %d: python-can read %r as %s at %d us on %s (ext %s rtr %s fd %s err %s dlc %d)" %
                         (no, line, back, us, m.channel, m.is_extended_id, m.is_remote_frame, m.is_fd,
                          m.is_error_frame, m.dlc))
            continue
        frames.append((us, m.arbitration_id, bytes(m.data)))
    # The ordinary use: the whole file through the reader python-can picks for a .log file.
    try:
        whole = [(round(m.timestamp * 1e6), m.arbitration_id, bytes(m.data)) for m in can.LogReader(log_path)]
    except Exception as e:
        whole = []
        probs.append("can.LogReader(%s): %s: %s" % (log_path, type(e).__name__, e))
    if not probs and whole != frames:
        probs.append("can.LogReader read %d frames, line by line %d (or they differ)" % (len(whole), len(frames)))
    if len(frames) != len(lines) and not probs:
        probs.append("%d lines but %d frames" % (len(lines), len(frames)))
    return frames, len(lines), probs


# ---- 2. canmatrix against the DBC and the trace -------------------------------------------
def counts_per_rev():
    m = re.search(r"kEncoderCountsPerRev\s*=\s*(\d+)", open(UNITS_HPP, encoding="utf-8").read())
    return int(m[1])


def llround(x):
    """C's llround: halves away from zero (Python's round() goes to even)."""
    return int(math.copysign(math.floor(abs(x) + 0.5), x))


def load_dbc(path=DBC):
    import canmatrix.formats
    return canmatrix.formats.loadp_flat(path)


def check_decode(frames, trace_path, db):
    import canmatrix
    probs, stats = [], {"frames": 0, "by_msg": {}}
    decoded = []
    for i, (us, cid, data) in enumerate(frames):
        f = db.frame_by_id(canmatrix.ArbitrationId(cid, extended=False))
        if f is None:
            probs.append("frame %d (t %d us): id 0x%03X not in the DBC" % (i, us, cid))
            continue
        if len(data) != f.size:
            probs.append("frame %d (t %d us): %s DLC %d, DBC says %d" % (i, us, f.name, len(data), f.size))
            continue
        vals = {}
        for name, s in f.decode(data).items():
            vals[name] = float(s.phys_value)
            if not (s.signal.min <= s.phys_value <= s.signal.max):
                probs.append("frame %d (t %d us): %s.%s = %s outside [%s|%s]" %
                             (i, us, f.name, name, s.phys_value, s.signal.min, s.signal.max))
        stats["frames"] += 1
        stats["by_msg"][f.name] = stats["by_msg"].get(f.name, 0) + 1
        decoded.append((i, us, f.name, vals))

    # Period structure: ENC k, SYNC k, then the node's frames of k (TORQUE k, STATUS, TIMING).
    enc, tau, pending, cur, last, ended = {}, {}, [], None, None, False
    for i, us, name, v in decoded:
        if ended:
            probs.append("frame %d: %s after the end-of-run SYNC" % (i, name))
        elif name == "ROBOT_SYNC":
            p = int(v["Period"])
            if p == END_OF_RUN:
                ended, cur = True, None
                if pending:
                    probs.append("frame %d: %d ROBOT_ENC before the end-of-run SYNC" % (i, len(pending)))
                continue
            if p != (0 if last is None else last + 1) or int(v["Counter"]) != p % 16:
                probs.append("frame %d: SYNC Period %d Counter %d after period %s" % (i, p, v["Counter"], last))
            if len(pending) != 1:
                probs.append("period %d: %d ROBOT_ENC frames before its SYNC (one expected)" % (p, len(pending)))
            for j, pv in pending:
                if int(pv["Counter"]) != p % 16:
                    probs.append("frame %d: ROBOT_ENC Counter %d in period %d" % (j, pv["Counter"], p))
                enc[p] = pv
            pending, cur, last = [], p, p
        elif name == "ROBOT_ENC":
            pending.append((i, v))
        elif name == "ROBOT_TORQUE":
            if cur is None:
                probs.append("frame %d: ROBOT_TORQUE before any SYNC" % i)
            elif int(v["Counter"]) != cur % 16:
                probs.append("frame %d: ROBOT_TORQUE Counter %d after SYNC %d" % (i, v["Counter"], cur))
            elif cur in tau:
                probs.append("frame %d: second ROBOT_TORQUE in period %d" % (i, cur))
            else:
                tau[cur] = v
    if not ended:
        probs.append("no end-of-run SYNC")

    # Values against the trace. Row k is period k (t = k dt).
    rows = list(csv.DictReader(open(trace_path, encoding="utf-8")))
    if len(rows) < 2:
        return stats, probs + ["%s: %d rows, no period length" % (trace_path, len(rows))]
    dt = float(rows[1]["t"]) - float(rows[0]["t"])
    lsb = {s.name: float(s.factor) for s in db.frame_by_name("ROBOT_TORQUE").signals}
    per_count = 2.0 * math.pi / counts_per_rev()
    d_tau, d_enc = 0.0, 0
    for k, r in enumerate(rows):
        if round(float(r["t"]) / dt) != k:
            probs.append("trace row %d: t = %s is not period %d" % (k, r["t"], k))
            continue
        if k not in tau:
            probs.append("period %d: no ROBOT_TORQUE on the bus" % k)
        else:
            for sig, col in (("Tau1", "tau1"), ("Tau2", "tau2")):
                d = abs(tau[k][sig] - float(r[col]))
                d_tau = max(d_tau, d / lsb[sig])
                if d > 0.5 * lsb[sig]:
                    probs.append("period %d: ROBOT_TORQUE %s = %.6g, trace %s = %s" % (k, sig, tau[k][sig], col, r[col]))
        if k not in enc:
            probs.append("period %d: no ROBOT_ENC on the bus" % k)
        else:
            for sig, col in (("Enc1", "q1"), ("Enc2", "q2")):
                want = llround(float(r[col]) / per_count)
                d_enc = max(d_enc, abs(int(enc[k][sig]) - want))
                if int(enc[k][sig]) != want:
                    probs.append("period %d: ROBOT_ENC %s = %d, trace %s = %s -> %d counts" %
                                 (k, sig, enc[k][sig], col, r[col], want))
            if enc[k]["Status1"] != 0 or enc[k]["Status2"] != 0:
                probs.append("period %d: ROBOT_ENC status %d %d (0 = ok)" % (k, enc[k]["Status1"], enc[k]["Status2"]))
    extra = sorted(set(tau) - set(range(len(rows))))
    if extra:
        probs.append("ROBOT_TORQUE of periods %s not in the trace (%d rows)" % (extra[:5], len(rows)))
    stats.update(periods=len(rows), torque_checked=len(tau), enc_checked=len(enc), max_tau_lsb=d_tau, max_enc_counts=d_enc)
    return stats, probs


# ---- 3. canplayer -> vcan -> candump in the CAN VM ----------------------------------------
GUEST = """# canplayer replays can.log (logged on vcan0) onto %(ifc)s; candump -L records %(ifc)s.
candump -r 8388608 -L %(ifc)s > /out/replay.log 2> /out/candump.err &
CD=$!
sleep 0.5
canplayer -I /payload/can.log %(ifc)s=vcan0
RC=$?
echo "canplayer rc=$RC"
sleep 0.5
kill $CD
wait $CD 2>/dev/null
exit $RC
"""


def replay_in_vm(log_path, can_hil, vm_cache, out):
    os.makedirs(out, exist_ok=True)
    script = os.path.join(out, "guest.sh")
    with open(script, "w", encoding="utf-8") as f:
        f.write(GUEST % {"ifc": REPLAY_IF})
    # can_hil is in the payload because the guest's init creates vcan0..2 with it.
    # One vCPU: this test runs beside the other CI tests (run_vm.sh, "Virtual CPUs").
    env = dict(os.environ, VM_TIMEOUT=str(VM_TIMEOUT_S - 30), VM_SMP="1")
    rc, _, _ = bounded([RUN_VM, vm_cache, out, script, can_hil, tool("candump"), tool("canplayer"), log_path],
                       VM_TIMEOUT_S, "the replay VM (run_vm.sh)", env=env)
    if rc != 0:
        return ["replay VM failed (rc %s); see %s/vm.log and guest.log" % (rc, out)]
    return []


def check_replay(frames, replay_path):
    import can
    probs = []
    try:
        got = [(m.channel, m.arbitration_id, bytes(m.data)) for m in can.LogReader(replay_path)]
    except Exception as e:
        return 0, ["python-can cannot read the replay capture %s: %s" % (replay_path, e)]
    chans = sorted(set(c for c, _, _ in got))
    if chans != [REPLAY_IF]:
        probs.append("replay captured on %s, expected %s only" % (chans, REPLAY_IF))
    want = [(cid, data) for _, cid, data in frames]
    have = [(cid, data) for _, cid, data in got]
    if len(have) != len(want):
        probs.append("replay: %d frames captured, can.log has %d" % (len(have), len(want)))
    for i, (a, b) in enumerate(zip(want, have)):
        if a != b:
            probs.append("replay frame %d: %03X#%s captured, can.log has %03X#%s" %
                         (i, b[0], b[1].hex().upper(), a[0], a[1].hex().upper()))
            break
    return len(have), probs


# ---- 4. pcap (LINKTYPE_CAN_SOCKETCAN) -> tshark -------------------------------------------
LINKTYPE_CAN_SOCKETCAN = 227


def write_pcap(frames, path):
    from scapy.layers.can import CAN
    from scapy.utils import wrpcap
    pkts = []
    for us, cid, data in frames:
        p = CAN(identifier=cid, length=len(data), data=data)
        p.time = us / 1e6
        pkts.append(p)
    wrpcap(path, pkts, linktype=LINKTYPE_CAN_SOCKETCAN)


def check_tshark(frames, pcap):
    probs = []
    with open(pcap, "rb") as f:
        hdr = f.read(24)
    magic, linktype = struct.unpack("<I", hdr[:4])[0], struct.unpack("<I", hdr[20:24])[0]
    if magic != 0xA1B2C3D4 or linktype != LINKTYPE_CAN_SOCKETCAN:
        probs.append("%s: magic 0x%08X link type %d, expected a pcap of link type 227" % (pcap, magic, linktype))
    rc, out, err = bounded([tool("tshark"), "-r", pcap, "-T", "fields", "-E", "separator=,",
                            "-e", "frame.protocols", "-e", "can.id", "-e", "can.len", "-e", "data"],
                           TSHARK_TIMEOUT_S, "tshark", stdout=subprocess.PIPE)
    if rc != 0:
        return 0, probs + ["tshark -r %s failed (rc %s): %s" % (pcap, rc, err.strip()[-300:])]
    rows = [ln.split(",") for ln in out.splitlines() if ln.strip()]
    if len(rows) != len(frames):
        probs.append("tshark read %d frames, can.log has %d" % (len(rows), len(frames)))
    for i, (row, (_, cid, data)) in enumerate(zip(rows, frames)):
        proto, tid, tlen, tdata = (row + ["", "", "", ""])[:4]
        if (not proto.startswith("can") or tid == "" or int(tid, 0) != cid or int(tlen or -1) != len(data)
                or tdata.lower() != data.hex()):
            probs.append("tshark frame %d: %s id %s len %s data %s, can.log has %03X#%s" %
                         (i, proto, tid, tlen, tdata, cid, data.hex().upper()))
            break
    return len(rows), probs


# ---- the run and the report ---------------------------------------------------------------
def run_can(can_hil, out, duration):
    run = os.path.join(out, "run")
    shutil.rmtree(run, ignore_errors=True)
    cmd = [can_hil, "run", SCENARIO, "--bus", "vm", "--duration", str(duration), "--out", run, "--no-plots"]
    print("interop: " + " ".join(cmd), flush=True)
    rc, _, _ = bounded(cmd, RUN_TIMEOUT_S, "can_hil run", env=dict(os.environ, VM_SMP="1"))
    if rc != 0:
        return ["can_hil run failed (rc %s); see %s" % (rc, run)]
    return []


def analyse(out, db):
    run = os.path.join(out, "run")
    log, trace = os.path.join(run, "can.log"), os.path.join(run, "trace.csv")
    results = []
    frames, n_lines, p1 = check_read(log)
    results.append(("1 python-can reads can.log", "%d lines, %d frames" % (n_lines, len(frames)), p1))
    stats, p2 = check_decode(frames, trace, db)
    results.append(("2 canmatrix decodes against the DBC, values == trace",
                    "%d frames decoded %s; %d periods: %d ROBOT_TORQUE, %d ROBOT_ENC checked; "
                    "max |Tau - tau| %.3g LSB, max |Enc - counts(q)| %d" %
                    (stats["frames"], dict(sorted(stats["by_msg"].items())), stats.get("periods", 0),
                     stats.get("torque_checked", 0), stats.get("enc_checked", 0), stats.get("max_tau_lsb", 0),
                     stats.get("max_enc_counts", 0)), p2))
    n3, p3 = check_replay(frames, os.path.join(out, "replay", "replay.log"))
    results.append(("3 canplayer -> %s -> candump equals can.log" % REPLAY_IF, "%d frames captured" % n3, p3))
    pcap = os.path.join(out, "can.pcap")
    write_pcap(frames, pcap)
    n4, p4 = check_tshark(frames, pcap)
    results.append(("4 tshark reads the SocketCAN pcap", "%d frames (pcap link type 227, by scapy)" % n4, p4))
    return results


def report(results, out):
    lines = []
    for name, what, probs in results:
        lines.append("[%s] %s: %s" % ("FAIL" if probs else "PASS", name, what))
        lines.extend("    " + p for p in probs[:10])
        if len(probs) > 10:
            lines.append("    ... %d more" % (len(probs) - 10))
    failed = sum(1 for r in results if r[2])
    lines.append("interop: %d passed, %d failed" % (len(results) - failed, failed))
    text = "\n".join(lines)
    print(text)
    with open(os.path.join(out, "interop_report.txt"), "w", encoding="utf-8") as f:
        f.write(text + "\n")
    return 1 if failed else 0


# ---- the checks can fail ------------------------------------------------------------------
def edit_line(line, fn):
    """Apply fn(id, bytearray) -> (id, bytes) to one candump -l line."""
    m = LOG_RE.match(line)
    cid, data = fn(int(m[4], 16), bytearray.fromhex(m[5]))
    return "(%s.%s) %s %03X#%s" % (m[1], m[2], m[3], cid, bytes(data).hex().upper())


def bites(out, db):
    run = os.path.join(out, "run")
    log = open(os.path.join(run, "can.log"), encoding="utf-8").read().splitlines()
    trace = os.path.join(run, "trace.csv")
    frames, _, p = check_read(os.path.join(run, "can.log"))
    if p or not os.path.exists(os.path.join(out, "replay", "replay.log")):
        print("interop --bites: %s holds no clean run (run the test first): %s" % (out, p[:1]))
        return 1
    # the 100th period's frames: ENC, SYNC, TORQUE
    k = 100
    idx = {name: next(i for i, ln in enumerate(log) if LOG_RE.match(ln)[4] == cid and
                      int(LOG_RE.match(ln)[1]) * 1000000 + int(LOG_RE.match(ln)[2]) >= k * 1000)
           for name, cid in (("enc", "021"), ("torque", "030"))}

    def tau1_plus_lsb(cid, d):
        v = (int.from_bytes(d[0:3], "little") + 1) & 0xFFFFFF
        d[0:3] = v.to_bytes(3, "little")
        return cid, d

    def enc2_plus_count(cid, d):
        w = int.from_bytes(d, "little") + (1 << 27)
        return cid, w.to_bytes(8, "little")

    tmp = tempfile.mkdtemp(prefix="interop_bites_")
    results = []

    def broken_log(name, i, fn=None, text=None):
        lines = list(log)
        lines[i] = text if text is not None else edit_line(lines[i], fn)
        path = os.path.join(tmp, name + ".log")
        with open(path, "w", encoding="utf-8") as f:
            f.write("\n".join(lines) + "\n")
        return path, lines[i]

    # 1: an unreadable line (a non-hex digit in the id)
    path, what = broken_log("unreadable", idx["torque"], text=log[idx["torque"]].replace(" 030#", " 0G0#"))
    _, _, p = check_read(path)
    results.append(("1 python-can: line '%s'" % what, p))
    # 2: Tau1 of one command 1 LSB off; Enc2 of one encoder frame 1 count off; a short frame; an unknown id
    for name, i, fn in (("tau1_lsb", idx["torque"], tau1_plus_lsb), ("enc2_count", idx["enc"], enc2_plus_count),
                        ("short", idx["torque"], lambda c, d: (c, d[:-1])),
                        ("unknown_id", idx["torque"], lambda c, d: (0x03F, d))):
        path, what = broken_log(name, i, fn)
        fr, _, p = check_read(path)
        _, p = check_decode(fr, trace, db)
        results.append(("2 canmatrix/trace: %s '%s'" % (name, what), p))
    # 2: the trace's applied torque of period k off by one LSB, the bus untouched
    rows = open(trace, encoding="utf-8").read().splitlines()
    hdr = rows[0].split(",")
    cells = rows[1 + k].split(",")
    c = hdr.index("tau2")
    cells[c] = repr(float(cells[c]) + 0.001)
    rows[1 + k] = ",".join(cells)
    btrace = os.path.join(tmp, "trace.csv")
    with open(btrace, "w", encoding="utf-8") as f:
        f.write("\n".join(rows) + "\n")
    _, p = check_decode(frames, btrace, db)
    results.append(("2 canmatrix/trace: trace tau2 of period %d +1 LSB" % k, p))
    # 3: the replay capture with one frame's data changed, and with one frame lost
    rep = open(os.path.join(out, "replay", "replay.log"), encoding="utf-8").read().splitlines()
    for name, fn in (("changed", lambda r: r[:200] + [r[200][:-1] + ("0" if r[200][-1] != "0" else "1")] + r[201:]),
                     ("lost", lambda r: r[:200] + r[201:])):
        path = os.path.join(tmp, "replay_%s.log" % name)
        with open(path, "w", encoding="utf-8") as f:
            f.write("\n".join(fn(rep)) + "\n")
        _, p = check_replay(frames, path)
        results.append(("3 replay: capture frame 200 %s" % name, p))
    # 4: one pcap record's last data byte changed
    pcap = os.path.join(tmp, "can.pcap")
    write_pcap(frames, pcap)
    raw = bytearray(open(pcap, "rb").read())
    off = 24
    for _ in range(300):  # skip 300 records: 16-byte record header, incl_len at +8
        off += 16 + struct.unpack("<I", raw[off + 8:off + 12])[0]
    incl = struct.unpack("<I", raw[off + 8:off + 12])[0]
    raw[off + 16 + incl - 1] ^= 0x01
    with open(pcap, "wb") as f:
        f.write(raw)
    _, p = check_tshark(frames, pcap)
    results.append(("4 tshark: pcap record 300's last data byte flipped", p))

    ok = True
    for name, p in results:
        print("[%s] %s%s" % ("BITES" if p else "MISSED", name, (": " + p[0]) if p else ": no problem reported"))
        ok = ok and bool(p)
    shutil.rmtree(tmp, ignore_errors=True)
    n_bit = sum(1 for _, p in results if p)
    print("interop --bites: %d passed, %d failed" % (n_bit, len(results) - n_bit))
    return 0 if ok else 1


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--can-hil")
    ap.add_argument("--vm-cache", default=os.path.join(SRC, "build", "vmcache"))
    ap.add_argument("--out", required=True)
    ap.add_argument("--duration", type=float, default=0.5)
    ap.add_argument("--reuse", action="store_true")
    ap.add_argument("--bites", action="store_true")
    a = ap.parse_args()
    need_tools()
    out = os.path.abspath(a.out)
    db = load_dbc()
    if a.bites:
        return bites(out, db)
    if not a.reuse:
        if not a.can_hil:
            ap.error("--can-hil is needed unless --reuse or --bites")
        os.makedirs(out, exist_ok=True)
        for step in (lambda: run_can(a.can_hil, out, a.duration),
                     lambda: replay_in_vm(os.path.join(out, "run", "can.log"), a.can_hil, a.vm_cache,
                                          os.path.join(out, "replay"))):
            p = step()
            if p:
                print("\n".join("interop: " + x for x in p))
                print("interop: 0 passed, 4 failed")
                return 1
    return report(analyse(out, db), out)


if __name__ == "__main__":
    sys.exit(main())
