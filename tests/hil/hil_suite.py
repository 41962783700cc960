#!/usr/bin/python3
"""CAN host-in-the-loop suite. Runs every CAN scenario of this build over real
SocketCAN -- native vcan when the kernel has it, else inside the VM (sim_host/vm) -- and checks:

  1. trace over CAN == trace in-process (byte for byte; columns a system cannot carry across
     the split are nan in the CAN trace and named)
  2. two lockstep runs give byte-identical can.log
  3. a third-party capture (can-utils candump -L on the same interface, running during the
     scenario) decodes against the DBC's scaling: every frame known, right DLC, in range, and
     the decoded commands / encoder values equal the trace's
  4. the fault matrix: every fault x system -- no NaN / out-of-range command on the bus, safe
     state within N = 3 periods of a data fault (the loop's rules: docs/architecture.md "The
     loop: safe-state semantics"), recovery after it, harmless faults harmless
     and, in every run, command frames all zero in every period the node reports safe
  5. lockstep throughput (x real time) per system; realtime runs complete with valid,
     zero-while-safe commands (their missed deadlines are reported: under TCG they measure
     the emulator, not the node)
  6. process death and restart (robot-vfc, lockstep and realtime): node SIGKILLed -> the
     plant declares it lost in the 4th period without commands, zero actuators from there,
     exit 3 and a failing summary with complete outputs; node restarted -> it answers the
     first SYNC sent after it started, the gap counted; plant SIGKILLed -> the node's first
     period after its last SYNC is a safe free-run tick, one tick timeout after that SYNC
     (docs/can.md "Process death and restart")

  hil_suite.py BUILD_DIR OUT_DIR [--bus auto|vm|vcan:IF] [--quick] [--reuse] [--bites]
  hil_suite.py BUILD_DIR OUT_DIR --spin
Writes OUT_DIR/report.md and OUT_DIR/report.json; exit 1 on any failed check.
The suite's VM has one vCPU (VM_SMP=1): it runs beside other tests, and blocking waits on one
vCPU keep their speed under load where spinning ones on two lose it (docs/can.md). --spin checks
the spinning waits instead: one VM with two vCPUs (VM_SMP=2) runs robot-vfc, wing-u20 and
uuv-track for SPIN_S each with --wait spin (can_hil batch, with the raw round trip after each);
each trace must equal the in-process one, and the plant, the node and the round trip must have
spun. Writes OUT_DIR/report-spin.json.
--reuse analyses an existing OUT_DIR again (no CAN runs). --bites proves the checks can
fail: it copies OUT_DIR, breaks the copy as a faulty node would (a command off by one LSB in
a trace, a column lost, a torque during a safe period, a missing trace; a node-kill run
exiting 0 as the plant did before the node-lost rule, a rejoin one period late, an unsafe
free-run tick after a plant kill), analyses the copy and exits 0 only if every break is
reported.
"""
import json
import os
import re
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(SRC, "hal", "can"))
import dbc_tool  # noqa: E402

N_BAD = 3  # fw::app::LoopConfig::max_bad_periods
SYSTEM_NAME = dict(dbc_tool.SYSTEMS)  # node id -> system name

# scenario -> (system, duration of the lockstep runs [s])
SCEN = {
    "can-fixture": ("fixture", 2.0),
    "robot-vfc": ("robot", 2.0),
    "robot-nf": ("robot", 1.0),
    "wing-u20": ("wing", 2.0),
    "wing-u15-lco": ("wing", 1.0),
    "uuv-track": ("uuv", 2.0),
}
FAULT_SCEN = ["can-fixture", "robot-vfc", "wing-u20", "uuv-track"]
W0, WL = 150, 20  # fault window [W0, W0+WL) periods
FPERIODS = 400    # fault run length [periods]: 0.4 s at 1 kHz, 1.0 s for the 400 Hz UUV
RATE_HZ = {"fixture": 1000.0, "robot": 1000.0, "wing": 1000.0, "uuv": 400.0}  # loop rates (DBC cycle times)
BUSLOAD_TOL = 0.5  # measured bus_load_pct vs the DBC figure [percentage points]
FAULT_TICK_MS = 200  # the node's free-run tick timeout in the fault runs (lockstep)
FAULTS = [
    ("drop", "drop=0.01,seed=3", "loss"),
    ("burst", "burst=%d:%d" % (W0, WL), "data"),
    ("dup", "dup=0.05,seed=3", "harmless"),
    ("dlc", "dlc=%d:%d" % (W0, WL), "data"),
    ("unknown_id", "unknown=%d:%d" % (W0, WL), "harmless"),
    ("stale", "stale=%d:%d" % (W0, WL), "data"),
    ("range", "range=%d:%d" % (W0, WL), "data"),
    ("nan", "nan=%d:%d" % (W0, WL), "data"),
    ("ifdown", "ifdown=%d:%d" % (W0, WL), "data"),
    ("delay", "delay=%d:%d" % (W0, WL), "data"),    # late frames are stale, never fresh
    ("replay", "replay=%d:%d" % (W0, WL), "data"),  # a 16-period-old copy beside the frame: invalid
]


# Process death and restart (can_hil run --node-kill / --node-restart / --plant-kill), robot-vfc,
# lockstep and realtime: name -> (mode, duration [s], option). The node is SIGKILLed at its
# period PK (after SYNC PK, before its commands), the plant at its period PK (before the
# sensor frames of PK). Lockstep restart: down 10 s, longer than the 4 periods x 2 s reply
# timeout, so the plant declares the node lost before the fresh node starts.
PK = 200
PROC = [
    ("node_kill", "lockstep", 0.6, "--node-kill %d" % PK),
    ("node_kill", "realtime", 0.6, "--node-kill %d" % PK),
    ("node_restart", "lockstep", 0.6, "--node-restart %d:10" % PK),
    ("node_restart", "realtime", 1.0, "--node-restart %d:0.2" % PK),
    ("plant_kill", "lockstep", 0.6, "--plant-kill %d" % PK),
    ("plant_kill", "realtime", 0.6, "--plant-kill %d" % PK),
]
PROC_SCEN = "robot-vfc"
HOLD = 3            # the plant's drive watchdog: commands held 3 periods, node lost in the 4th
SIGKILL_RC = 137    # 128 + SIGKILL
NODE_LOST_RC = 3    # PlantSide::kNodeLost
TICK_MS = {"lockstep": 1000, "realtime": 3}  # the node's default tick timeouts
# How late after its tick timeout a node may go safe once the plant is gone: the socket poll
# granularity + scheduling in the one-vCPU TCG VM, which shares the host's two CPUs with the
# other CI tests (10.3 ms seen for the 3 ms realtime tick; 44.9 ms for the 1,000 ms lockstep
# tick in a clean-clone CI run beside the ASan suite, 1.6 ms when run alone). A node that missed
# its first free-run tick would go safe a whole tick later, far outside either bound.
TICK_SLACK_MS = {"lockstep": 100, "realtime": 26}


def sync_times(path):
    """[(t, period)] of the SYNC frames in a can.log, in log order (boot pings and the
    end-of-run SYNC left out)."""
    out = []
    if not os.path.exists(path):
        return out
    for line in open(path):
        m = re.match(r"\((\d+\.\d+)\) \S+ ([0-9A-Fa-f]{3})#([0-9A-Fa-f]*)", line)
        if m is None or int(m.group(2), 16) & 0x1F != 0 or len(m.group(3)) < 8:
            continue
        period = int.from_bytes(bytes.fromhex(m.group(3)[:8]), "little") & 0x0FFFFFFF
        if period < 0x0FFFFFFE:
            out.append((float(m.group(1)), period))
    return out


def check_process(d, kind, mode, rate):
    """One process-fault run: the figures of the report table and whether it passed (with
    the reasons it did not)."""
    k = kv(os.path.join(d, "summary_can.txt"))
    r = {"mode": mode, "fault": kind, "plant_rc": k.get("plant_rc"), "node_rc": k.get("node_rc"),
         "ok": k.get("ok"), "why": []}

    def need(cond, what):
        if not cond:
            r["why"].append(what)

    # realtime: can.log stamps the plant's own frames with CLOCK_MONOTONIC, the clock of the
    # runner's kill time and the node's start time (one VM); the plant's SYNC k was sent at
    # syncs[k] (a plant slower than 1/dt lags its schedule, so the time says which period)
    syncs = sync_times(os.path.join(d, "can.log")) if mode == "realtime" else []

    def plant_period(mono):  # the last period whose SYNC went out at or before `mono`
        if mono is None or mono < 0 or not syncs:
            return None
        before = [p for t, p in syncs if t <= mono]
        return before[-1] if before else None

    if kind in ("node_kill", "node_restart"):
        r["killed_at"] = k.get("node_killed_period")
        r["plant_period_at_kill"] = PK if mode == "lockstep" else plant_period(k.get("killed_mono_s"))
        r["detected_at"] = k.get("node_lost_first_period") if kind == "node_restart" and mode == "lockstep" else k.get(
            "node_lost_last_period")
        r["lost_events"] = k.get("node_lost_events")
        r["missing_periods"] = k.get("node_missing_periods")
        r["zero_periods"] = k.get("node_zero_periods")
        need(k.get("node_killed_rc") == SIGKILL_RC and r["killed_at"] == PK, "node SIGKILLed at period %d" % PK)
        need(os.path.exists(os.path.join(d, "result.txt")), "result.txt written")
        try:
            h, rows = csv(os.path.join(d, "plant.csv"))
            ik, i1, i2 = h.index("k"), h.index("tau1"), h.index("tau2")
            ks = [int(float(x[ik])) for x in rows]
            zero = [int(float(x[ik])) for x in rows if float(x[i1]) == 0.0 and float(x[i2]) == 0.0]
        except (OSError, ValueError, IndexError):
            ks, zero, rows = [], [], []
        n = int(k.get("periods", -1))
        need(ks == list(range(n)) and n > 0, "plant.csv complete (%d rows of %d periods)" % (len(ks), n))
        try:
            trace_rows = len(csv(os.path.join(d, "trace.csv"))[1])
        except OSError:
            trace_rows = -1
        need(trace_rows == n, "trace.csv merged with every period (%d rows)" % trace_rows)
        det = r["detected_at"]
        zero_set = set(zero)
        if kind == "node_kill":
            need(r["plant_rc"] == NODE_LOST_RC and k.get("ok") == 0.0 and k.get("node_lost_at_end") == 1.0,
                 "plant exit %d, failing summary, node lost at the end" % NODE_LOST_RC)
            # lost in the (HOLD + 1)-th period without commands: exactly PK + HOLD in lockstep;
            # in realtime no later than the plant's period at the kill + HOLD (+1: that
            # period may still have had its commands); earlier when deadlines were already
            # missed (TCG)
            ref = r["plant_period_at_kill"]
            need(det is not None and ref is not None and (det == PK + HOLD if mode == "lockstep" else 0 <= det <= ref + HOLD + 1),
                 "node lost at period %s (bound %s)" % (det, None if ref is None else ref + HOLD + (0 if mode == "lockstep" else 1)))
            r["zero_from"] = det if det is not None and all(p in zero_set for p in range(int(det), n)) else None
            need(r["zero_from"] is not None, "actuators zero from the loss to the end")
            r["rejoin"] = None
        else:
            first = k.get("node_first_period")
            r["node_first_period"] = first
            r["rejoin"] = k.get("node_rejoined_period")
            need(first is not None and first > PK, "the fresh node served periods after the kill")
            if mode == "lockstep":
                # the plant waits in full once the fresh node's boot-up STATUS arrives: it
                # rejoins at the first SYNC it receives, the loss and the gap counted
                need(r["plant_rc"] == 0 and k.get("ok") == 1.0 and r["node_rc"] == 0, "run passes after the rejoin")
                need(det == PK + HOLD and r["rejoin"] == first and k.get("node_lost_at_end") == 0.0,
                     "lost at %d, rejoined at the fresh node's first period (%s, %s)" % (PK + HOLD, r["rejoin"], first))
                need(r["lost_events"] == 1 and r["missing_periods"] == first - PK and r["zero_periods"] == first - PK - HOLD,
                     "gap counted: %s periods without commands, %s zero" % (r["missing_periods"], r["zero_periods"]))
                r["zero_from"] = det if det is not None and all(p in zero_set for p in range(int(det), int(first))) else None
                need(r["zero_from"] is not None, "actuators zero from the loss to the rejoin")
            else:
                # the fresh node's first SYNC is the next one the plant sent after the node
                # opened its socket; realtime deadlines under TCG are the emulator's (reported)
                # (the node's clock before it opened its socket, and after: no SYNC sent before
                # the first can reach it, every one sent after the second does)
                lo, hi = plant_period(k.get("node_open_mono_s")), plant_period(k.get("node_start_mono_s"))
                r["next_sync_after_start"] = None if lo is None or hi is None else "%d..%d" % (lo + 1, hi + 1)
                need(lo is not None and hi is not None and first is not None and lo + 1 <= first <= hi + 1,
                     "first period %s = the next SYNC after the node started (%s)" % (first, r["next_sync_after_start"]))
                need(r["missing_periods"] is not None and first is not None and r["plant_period_at_kill"] is not None and
                     r["missing_periods"] >= first - r["plant_period_at_kill"] - 1, "gap counted")
                r["zero_from"] = det
    else:  # plant_kill
        tick = TICK_MS[mode]
        r["killed_at"] = k.get("plant_killed_period")
        r["last_sync"] = k.get("node_last_sync_period")
        r["detected_at"] = k.get("node_free_run_period")
        r["safe_after_sync_ms"] = k.get("node_free_run_after_sync_ms")
        r["safe_after_kill_ms"] = k.get("node_safe_after_kill_ms")
        r["bound_ms"] = tick + TICK_SLACK_MS[mode]
        r["zero_from"] = r["detected_at"]
        r["rejoin"] = None
        need(k.get("plant_killed_rc") == SIGKILL_RC and r["killed_at"] == PK and k.get("ok") == 0.0,
             "plant SIGKILLed at period %d, run failed" % PK)
        need(r["last_sync"] is not None and r["last_sync"] < PK and r["detected_at"] == r["last_sync"] + 1 and
             k.get("node_free_run_safe") == 1.0, "the first period after the last SYNC is a safe free-run tick")
        need(k.get("node_ticks_after_sync", 0) >= 1 and k.get("node_safe_after_sync") == k.get("node_ticks_after_sync"),
             "every tick after the last SYNC safe")
        need(r["safe_after_sync_ms"] is not None and tick <= r["safe_after_sync_ms"] <= tick + TICK_SLACK_MS[mode],
             "safe %s ms after the last SYNC (tick %d ms + %d)" % (r["safe_after_sync_ms"], tick, TICK_SLACK_MS[mode]))
        need(r["node_rc"] == 0 and all(os.path.exists(os.path.join(d, f)) for f in ("node_result.txt", "timing.json")),
             "node ended cleanly with node_result.txt and timing.json")
        last = None
        try:
            h, rows = csv(os.path.join(d, "node.csv"))
            last = int(float(rows[-1][h.index("k")]))
        except (OSError, ValueError, IndexError):
            pass
        need(last is not None and r["detected_at"] is not None and last >= r["detected_at"], "node.csv holds the safe ticks")
    r["pass"] = not r["why"]
    return r


# Columns a CAN run cannot fill, per system: nan in the CAN trace, finite in-process. None: every
# column, the derived ones too (the wing's V2 and |x~| from the plant's true state and the node's
# estimates and K-filter estimate, joined at the merge), is compared. Any all-nan column is a loss.
NOT_OVER_CAN = {}


def commands_by_period(dbc, path):
    """Command frames of a plant-side can.log by period (a reply follows the SYNC of its
    period): {k: [(message name or None, {signal: value}, problems)]}; boot pings and the
    end-of-run SYNC are not periods, and a command frame before any SYNC is kept under None,
    so every command frame on the bus is here."""
    out, period = {}, None
    if not os.path.exists(path):
        return out
    for line in open(path):
        p = dbc_tool.parse_log_line(line)
        if p is None:
            continue
        _, _, cid, data = p
        m, vals, pr = dbc_tool.decode_frame(dbc, cid, data)
        if m is not None and m.name.endswith("_SYNC"):
            k = int(vals.get("Period", -1))
            period = k if k < 268435454 else None
        elif 0x10 <= (cid & 0x1F) < 0x18:
            out.setdefault(period, []).append((None if m is None else m.name, vals, pr))
    return out


def node_safe(path):
    """{k: safe} from node.csv. A period index the node logged more than once (a free-run tick
    numbered k, then SYNC k; in realtime the node free-runs ahead and the plant's SYNCs take
    it back, so one k can stand in several rows) is safe only if every one of its rows is:
    each row sent its own command frames with the counter k mod 16, so a non-zero frame of k
    is a fault only when no row of k could have sent it."""
    safe = {}
    try:
        h, rows = csv(path)
        ik, isafe = h.index("k"), h.index("safe")
        for row in rows:
            k = int(float(row[ik]))
            safe[k] = safe.get(k, True) and row[isafe] == "1"
    except (OSError, ValueError, IndexError):
        pass
    return safe


LAG_WINDOW = 64  # realtime: how many periods back a command frame read late may come from


def nonzero_while_safe(cmds, safe, lag=0):
    """Periods the node reports safe whose command frames carry a non-zero value. lag = 0
    (lockstep): a frame belongs to the period of the SYNC before it in can.log. lag > 0
    (realtime, where the plant falls behind and reads a frame periods late, and the node
    free-runs ahead of the plant's last SYNC when SYNCs come late): a frame read in period k
    came from a period j with j = its counter mod 16, at most `lag` before or after k; it is
    flagged only if every such j is a period the node reports safe."""
    out = []
    for k, frames in cmds.items():
        if k is None:
            continue
        for _, vals, _ in frames:
            if not any(v != 0 for sig, v in vals.items() if sig != "Counter"):
                continue
            if lag == 0 or "Counter" not in vals:
                senders = [k]
            else:
                c = int(vals["Counter"]) % 16
                senders = [p for p in range(max(0, k - lag), k + lag + 1) if p % 16 == c and p in safe]
            if senders and all(safe.get(p) for p in senders):
                out.append(k)
                break
    return sorted(out)


def sh(cmd, **kw):
    return subprocess.run(cmd, shell=isinstance(cmd, str), **kw)


def kv(path):
    d = {}
    if not os.path.exists(path):
        return d
    for line in open(path):
        p = line.rstrip("\n").split(" ", 1)
        if len(p) == 2:
            try:
                d[p[0]] = float(p[1])
            except ValueError:
                d[p[0]] = p[1]
    return d


def csv(path):
    rows = [l.rstrip("\n").split(",") for l in open(path)]
    return rows[0], rows[1:]


def set_column(path, column, fn):
    """Rewrite one column of a trace: value -> fn(row index, value)."""
    h, rows = csv(path)
    i = h.index(column)
    with open(path, "w") as f:
        f.write(",".join(h) + "\n")
        for n, r in enumerate(rows):
            r[i] = fn(n, r[i])
            f.write(",".join(r) + "\n")


def trace_identity(system, can_trace, ref_trace):
    """The CAN run's trace against the in-process one: every value identical as text, except the
    columns the split run cannot compute (NOT_OVER_CAN, nan in every CAN row), which must be real
    in-process. Returns trace_identical, trace_rows, not_over_can and columns_lost (nan over CAN
    but finite in-process)."""
    res = {}
    try:
        ha, ra = csv(can_trace)
        hb, rb = csv(ref_trace)
        allowed = NOT_OVER_CAN.get(system, set())
        skip = [i for i in range(len(ha)) if ha[i] in allowed and all(r[i] == "nan" for r in ra)]
        # the columns left out must be real in-process (finite somewhere), else nothing is compared
        ref_real = all(any(r[ha.index(c)] != "nan" for r in rb) for c in (ha[i] for i in skip)) if ha == hb else False
        res["trace_identical"] = ha == hb and len(ra) == len(rb) and len(ra) > 0 and ref_real and all(
            all(x[i] == y[i] for i in range(len(x)) if i not in skip) for x, y in zip(ra, rb))
        res["trace_rows"] = len(ra)
        res["not_over_can"] = [ha[i] for i in skip]
        lost = [ha[i] for i in range(len(ha)) if i not in skip and all(r[i] == "nan" for r in ra)
                and any(r[i] != "nan" for r in rb)]
        if lost:
            res["columns_lost"] = lost
    except (OSError, IndexError, ValueError):
        res["trace_identical"] = False
    return res


def bites(build, out):
    """Break a copy of a finished suite's outputs the way faulty nodes would, analyse it with
    --reuse, and require every break to be reported. Exit 0 only then."""
    dbc = dbc_tool.parse(os.path.join(SRC, "hal", "can", "lonkar.dbc"))
    copy = out.rstrip("/") + ".bites"
    shutil.rmtree(copy, ignore_errors=True)
    shutil.copytree(out, copy)
    expect = []
    # 1. robot-vfc: one torque command 1 LSB (1 mN m) off in one period -- the node and the
    #    plant agree with each other, only the in-process reference tells
    set_column(os.path.join(copy, "robot-vfc", "a", "trace.csv"), "tau1",
               lambda n, v: repr(float(v) + 1e-3) if n == 100 else v)
    expect += ["robot-vfc: CAN trace == inproc trace", "robot-vfc: DBC-decoded commands/encoders equal the trace"]
    # 2. uuv-track: a column lost on the way (all nan over CAN, finite in-process)
    set_column(os.path.join(copy, "uuv-track", "a", "trace.csv"), "u1", lambda n, v: "nan")
    expect += ["uuv-track: columns nan over CAN but not in-process: u1"]
    # 3. wing-u20: a run that wrote no trace
    os.remove(os.path.join(copy, "wing-u20", "a", "trace.csv"))
    expect += ["wing-u20: CAN run passed and wrote its trace"]
    # 4. robot-vfc under burst: a torque of 1 mN m sent in a period the node reports safe
    d = os.path.join(copy, "fault", "robot-vfc", "burst")
    safe = node_safe(os.path.join(d, "node.csv"))
    k_safe = min(k for k, v in safe.items() if v)
    lines = open(os.path.join(d, "can.log")).read().split("\n")
    period, done = None, False
    for n, line in enumerate(lines):
        p = dbc_tool.parse_log_line(line)
        if p is None:
            continue
        _, _, cid, data = p
        m, vals, _ = dbc_tool.decode_frame(dbc, cid, data)
        if m is not None and m.name == "ROBOT_SYNC":
            period = int(vals["Period"])
        elif m is not None and m.name == "ROBOT_TORQUE" and period == k_safe and not done:
            head, data = line.split("#")
            lines[n] = head + "#01" + data[2:]
            done = True
    open(os.path.join(d, "can.log"), "w").write("\n".join(lines))
    expect += ["fault burst x robot-vfc"]
    # 5. node killed, never back: the plant's exit and summary as the code before the rule
    #    wrote them (exit 0, passing, no node_lost_at_end)
    p = os.path.join(copy, "proc", "node_kill", "lockstep", "summary_can.txt")
    if os.path.exists(p):
        lines = [l for l in open(p) if not l.startswith(("plant_rc ", "ok ", "node_lost_at_end "))]
        open(p, "w").write("ok 1\nplant_rc 0\n" + "".join(lines))
        expect += ["process node_kill x lockstep"]
    # 6. node restart: a rejoin one period after the fresh node's first SYNC
    p = os.path.join(copy, "proc", "node_restart", "lockstep", "summary_can.txt")
    if os.path.exists(p):
        t = kv(p)
        lines = [l for l in open(p) if not l.startswith("node_rejoined_period ")]
        open(p, "w").write("".join(lines) + "node_rejoined_period %g\n" % (t.get("node_rejoined_period", 0) + 1))
        expect += ["process node_restart x lockstep"]
    # 7. plant killed: the node's first tick after the last SYNC not safe
    p = os.path.join(copy, "proc", "plant_kill", "realtime", "summary_can.txt")
    if os.path.exists(p):
        lines = [l for l in open(p) if not l.startswith("node_free_run_safe ")]
        open(p, "w").write("".join(lines) + "node_free_run_safe 0\n")
        expect += ["process plant_kill x realtime"]
    r = sh([sys.executable, os.path.abspath(__file__), build, copy, "--reuse"], stdout=subprocess.DEVNULL)
    failures = json.load(open(os.path.join(copy, "report.json")))["failures"]
    missed = [e for e in expect if not any(f.startswith(e) for f in failures)]
    extra = [f for f in failures if not any(f.startswith(e) for e in expect)]
    for e in expect:
        print("hil_suite --bites: %-70s %s" % (e, "reported" if e not in missed else "NOT REPORTED"))
    if extra:
        print("hil_suite --bites: also reported: %s" % ", ".join(extra))
    print("hil_suite --bites: %d of %d breaks reported (analysis exit %d)" % (len(expect) - len(missed), len(expect),
                                                                           r.returncode))
    return 0 if not missed and r.returncode != 0 and done else 1


SPIN_SCEN = ("robot-vfc", "wing-u20", "uuv-track")
SPIN_S = 1.0


def spin_check(build, out):
    can_hil = os.path.join(build, "sim_host", "can", "can_hil")
    hil = os.path.join(build, "sim_host", "hil", "hil")
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    env = dict(os.environ, VM_SMP="2", VM_TIMEOUT="900")
    t0 = time.time()
    sh([can_hil, "batch", ",".join(SPIN_SCEN), "--bus", "vm", "--duration", str(SPIN_S), "--wait", "spin",
        "--no-plots", "--out", out], env=env, stdout=subprocess.DEVNULL)
    report, failures = {"elapsed_s": time.time() - t0, "scenarios": {}}, []
    for s in SPIN_SCEN:
        d = os.path.join(out, s)
        ref = os.path.join(d, "inproc")
        sh([hil, "run", s, "--bus", "inproc", "--duration", str(SPIN_S), "--out", ref, "--no-plots"],
           stdout=subprocess.DEVNULL)
        k = kv(os.path.join(d, "summary_can.txt"))
        r = trace_identity(SCEN[s][0], os.path.join(d, "trace.csv"), os.path.join(ref, "trace.csv"))
        r.update({key: k.get(key) for key in ("ok", "vm_smp", "plant_wait_spin", "node_wait_spin", "rtt_spin",
                                              "x_realtime", "rtt_wall_mean_us", "periods", "plant_t0_mono_s",
                                              "node_last_sync_mono_s")})
        if r["periods"] and r["plant_t0_mono_s"] is not None and r["node_last_sync_mono_s"] is not None:
            r["steady_period_wall_us"] = 1e6 * (r["node_last_sync_mono_s"] - r["plant_t0_mono_s"]) / (r["periods"] - 1)
        report["scenarios"][s] = r
        for cond, what in ((r["ok"] == 1.0, "run passed"), (r["trace_identical"], "CAN trace == inproc trace"),
                           (r["vm_smp"] == 2.0, "the VM had 2 vCPUs (vm_smp %s)" % r["vm_smp"]),
                           ([r["plant_wait_spin"], r["node_wait_spin"], r["rtt_spin"]] == [1.0] * 3,
                            "plant, node and round trip spun (%s, %s, %s)" % (r["plant_wait_spin"], r["node_wait_spin"],
                                                                             r["rtt_spin"]))):
            if not cond:
                failures.append("%s: %s" % (s, what))
        f = lambda v, fmt: (fmt % v) if isinstance(v, float) else "-"
        print("hil_suite --spin: %-10s trace == inproc %s, %s x real time (start-up included), steady period %s us, "
              "raw round trip %s us" % (s, "yes" if r["trace_identical"] else "NO", f(r["x_realtime"], "%.2f"),
                                        f(r.get("steady_period_wall_us"), "%.0f"), f(r["rtt_wall_mean_us"], "%.0f")),
              flush=True)
    report["failures"] = failures
    json.dump(report, open(os.path.join(out, "report-spin.json"), "w"), indent=1)
    for f in failures:
        print("hil_suite --spin: FAIL " + f)
    print("hil_suite --spin: %s (%.0f s)" % ("FAIL" if failures else "PASS", report["elapsed_s"]))
    return 1 if failures else 0


def main():
    build, out = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    if "--bites" in sys.argv:
        return bites(build, out)
    if "--spin" in sys.argv:
        return spin_check(build, out)
    bus = "auto"
    quick = "--quick" in sys.argv
    if "--bus" in sys.argv:
        bus = sys.argv[sys.argv.index("--bus") + 1]
    can_hil = os.path.join(build, "sim_host", "can", "can_hil")
    hil = os.path.join(build, "sim_host", "hil", "hil")
    dbc = dbc_tool.parse(os.path.join(SRC, "hal", "can", "lonkar.dbc"))
    listed = sh([can_hil, "list"], capture_output=True, text=True).stdout.split()
    scen = {s: v for s, v in SCEN.items() if s in listed}
    if quick:
        scen = {s: v for s, v in scen.items() if s in ("can-fixture", "robot-vfc")}
    reuse = "--reuse" in sys.argv  # analyse an existing OUT_DIR again (no runs)
    if not reuse:
        shutil.rmtree(out, ignore_errors=True)
        os.makedirs(out)

    # ---- where: native vcan or VM --------------------------------------------------------
    if reuse:
        bus = json.load(open(os.path.join(out, "report.json")))["bus"]
    if bus == "auto":
        r = sh([can_hil, "mkvcan", "vcan0"], capture_output=True, text=True)
        bus = "vcan:vcan0" if r.returncode == 0 else "vm"
    where = "native vcan" if bus.startswith("vcan:") else "VM (qemu-system-x86_64, Debian kernel, vcan)"
    iface = bus[5:] if bus.startswith("vcan:") else "vcan0"
    print("hil_suite: bus %s -> %s" % (bus, where), flush=True)

    # ---- the command list (same commands natively or in the guest) -----------------------
    guest_out = "/out" if bus == "vm" else out
    cmds = []
    for s, (_, dur) in scen.items():
        base = "%s/%s" % (guest_out, s)
        common = "--bus vcan:%s --no-plots --duration %g" % (iface, dur)
        # run a with a third-party capture on the same interface
        cmds.append("candump -r 8388608 -L %s > %s/candump_%s.log 2>/dev/null & CD=$!; sleep 0.3; "
                    "can_hil run %s --out %s/a %s; sleep 0.3; kill $CD; wait $CD 2>/dev/null" %
                    (iface, guest_out, s, s, base, common))
        cmds.append("can_hil run %s --out %s/b %s" % (s, base, common))
        # the raw round trip of this system's period frames in the same machine, beside run b
        cmds.append("can_hil rtt --if %s --system %s --periods 1000 --out %s/rtt.txt" % (iface, scen[s][0], base))
    # Tick timeout of the fault runs (lockstep): the node free-runs a period when no SYNC came
    # within it. 200 ms is ten times the longest lockstep period seen under TCG with the other
    # core busy (a 20 ms timeout free-ran spuriously there and turned a dup row safe). The
    # plant holds each down period of an ifdown row for the tick + 2 ms (0.202 s; the suite
    # checks the run's wall time for it). Not the lockstep default (1 s): 20 down periods
    # would be 20.04 s without a SYNC, past the node's 20 s idle exit.
    for s in [x for x in FAULT_SCEN if x in scen]:
        for name, spec, _ in FAULTS:
            cmds.append("can_hil run %s --out %s/fault/%s/%s --bus vcan:%s --no-plots --duration %g --fault %s "
                        "--tick-timeout-ms %d" % (s, guest_out, s, name, iface, FPERIODS / RATE_HZ[scen[s][0]], spec,
                                                 FAULT_TICK_MS))
    if PROC_SCEN in scen:
        for kind, mode, dur, opt in PROC:
            cmds.append("can_hil run %s --out %s/proc/%s/%s --bus vcan:%s --no-plots --duration %g --mode %s %s" %
                        (PROC_SCEN, guest_out, kind, mode, iface, dur, mode, opt))
    rt = [s for s in ("can-fixture", "robot-vfc") if s in scen]
    for s in rt:
        cmds.append("can_hil run %s --out %s/rt/%s --bus vcan:%s --no-plots --duration 1 --mode realtime" %
                    (s, guest_out, s, iface))

    t0 = time.time()
    if reuse:
        pass
    elif bus == "vm":
        script = os.path.join(out, "guest.sh")
        with open(script, "w") as f:
            f.write("export PATH=/payload:$PATH\nmkdir -p /out\n")
            for c in cmds:
                f.write(c + " || echo \"CMD FAILED: %s\"\n" % c.replace('"', "'")[:80])
        env = dict(os.environ, VM_TIMEOUT="2400", VM_SMP="1")
        r = sh([os.path.join(SRC, "sim_host", "vm", "run_vm.sh"), os.path.join(SRC, "build", "vmcache"), out, script,
                can_hil, shutil.which("candump") or "/usr/bin/candump"], env=env)
        if not os.path.exists(os.path.join(out, "guest.log")):
            print("hil_suite: VM run failed")
            return 1
    else:
        env = dict(os.environ, PATH=os.path.dirname(can_hil) + ":" + os.environ["PATH"])
        for c in cmds:
            sh("mkdir -p %s; %s" % (out, c), env=env)
    elapsed = time.time() - t0

    report = {"where": where, "bus": bus, "elapsed_s": elapsed, "scenarios": {}, "faults": {}, "realtime": {}}
    if bus == "vm":
        # run_vm.sh's verdict: which accelerator ran the guest, why, and the boot phases' times
        acc = {}
        for line in open(os.path.join(out, "vm-accel.txt")) if os.path.exists(os.path.join(out, "vm-accel.txt")) else []:
            k, _, v = line.rstrip("\n").partition(" ")
            acc[k] = v
        report["vm"] = acc
        print("hil_suite: VM accelerator %s (%s), boot %s s" % (acc.get("accel", "?"), acc.get("reason", "?"),
                                                               acc.get("boot_s", "?")), flush=True)
    failures = []

    def check(cond, what):
        if not cond:
            failures.append(what)
        return cond

    # ---- 1..3, 5 per scenario -------------------------------------------------------------
    for s, (system, dur) in scen.items():
        d = os.path.join(out, s)
        ref = os.path.join(d, "inproc")
        os.makedirs(ref, exist_ok=True)
        if s == "can-fixture":
            sh([can_hil, "inproc", s, "--out", ref, "--duration", str(dur)])
        else:
            sh([hil, "run", s, "--bus", "inproc", "--duration", str(dur), "--out", ref, "--no-plots"],
               stdout=subprocess.DEVNULL)
        res = {}
        ka = kv(os.path.join(d, "a", "summary_can.txt"))
        res["ok_run"] = check(ka.get("ok") == 1.0 and os.path.exists(os.path.join(d, "a", "trace.csv")),
                              s + ": CAN run passed and wrote its trace")
        # 1. trace identity
        res.update(trace_identity(system, os.path.join(d, "a", "trace.csv"), os.path.join(ref, "trace.csv")))
        if res.get("columns_lost"):
            check(False, s + ": columns nan over CAN but not in-process: " + ",".join(res["columns_lost"]))
        check(res["trace_identical"], s + ": CAN trace == inproc trace")
        # 2. can.log identity
        try:
            la = open(os.path.join(d, "a", "can.log"), "rb").read()
            lb = open(os.path.join(d, "b", "can.log"), "rb").read()
            res["canlog_identical"] = la == lb and len(la) > 0
            res["canlog_frames"] = la.count(b"\n")
        except OSError:
            res["canlog_identical"] = False
        check(res["canlog_identical"], s + ": two lockstep can.log byte-identical")
        # 3. third-party capture decoded against the DBC
        cap = os.path.join(out, "candump_%s.log" % s)
        frames, probs, by_name = 0, 0, {}
        period = None
        if os.path.exists(cap):
            for line in open(cap):
                p = dbc_tool.parse_log_line(line)
                if p is None:
                    continue
                _, _, cid, data = p
                m, vals, pr = dbc_tool.decode_frame(dbc, cid, data)
                frames += 1
                is_ping = m is not None and m.name.endswith("_SYNC") and vals.get("Period", 0) >= 268435454
                if pr and not is_ping:
                    probs += 1
                if m is None or is_ping:
                    continue
                if m.name.endswith("_SYNC"):
                    period = int(vals["Period"])
                elif period is not None:
                    # a frame after SYNC k belongs to period k (node replies); sensor frames
                    # precede the SYNC of their period: k + 1
                    k = period + 1 if (cid & 0x1F) < 0x10 else period
                    if int(vals.get("Counter", -1)) == k % 16:  # else a SYNC was lost in the capture
                        by_name.setdefault(m.name, {})[k] = vals
        res["capture_frames"] = frames
        res["capture_problems"] = probs
        # decoded physical values against the trace, per period (aligned on the SYNC frames, so
        # a frame the capturing socket dropped is counted as missing, not as a mismatch)
        match = None
        missing = 0
        try:
            h, rows = csv(os.path.join(d, "a", "trace.csv"))
            col = {c: i for i, c in enumerate(h)}
            pairs = {"robot": [("ROBOT_TORQUE", "Tau1", "tau1", 1.0), ("ROBOT_TORQUE", "Tau2", "tau2", 1.0),
                               ("ROBOT_ENC", "Enc1", "qm1", 2 * 3.141592653589793 / 4096)],
                     "wing": [("WING_FLAP_CMD", "FlapCmd", "u", 1.0)],
                     "uuv": [("UUV_THRUST", "Thrust", "u1", 1.0)],
                     "fixture": [("FIX_TORQUE", "Tau", "tau", 1.0)]}[system]
            match = True
            for msgname, sig, column, f in pairs:
                got = by_name.get(msgname, {})
                for k, r in enumerate(rows):
                    if k not in got:
                        missing += 1
                        continue
                    if abs(got[k][sig] * f - float(r[col[column]])) > 1e-9:
                        match = False
            match = match and missing <= len(rows) // 100
        except (OSError, KeyError, IndexError):
            match = False
        res["capture_matches_trace"] = match
        res["capture_missing"] = missing
        check(frames > 0 and probs == 0, s + ": candump capture decodes against the DBC without problems")
        check(match is True, s + ": DBC-decoded commands/encoders equal the trace")
        # 5. throughput + bus figures; throughput from run b (no capture beside it), next to
        # the raw round trip of the same frames (can_hil rtt) and the CPU of each process
        kb = kv(os.path.join(d, "b", "summary_can.txt"))
        rtt = kv(os.path.join(d, "rtt.txt"))
        res["x_realtime"] = kb.get("x_realtime")
        res["x_realtime_with_capture"] = ka.get("x_realtime")
        res["rtt_wall_mean_us"] = rtt.get("rtt_wall_mean_us")
        res["rtt_x_realtime"] = rtt.get("rtt_x_realtime")
        per = kb.get("periods") or 0
        res["period_wall_us"] = 1e6 * kb["wall_s"] / per if per and kb.get("wall_s") else None
        for who in ("plant", "node"):
            u, y = kb.get(who + "_prof_user_us"), kb.get(who + "_prof_sys_us")
            res[who + "_cpu_us"] = (u + y) if u is not None and y is not None else None
            res[who + "_sys_us"] = y
        res["bus_load_pct"] = ka.get("bus_load_pct")
        # the measured load of the run (worst-case bits of every frame that crossed the bus /
        # simulated time) must agree with the DBC's figure for the system and stay <= 50 %
        dbc_pct = {SYSTEM_NAME.get(k): v["load_pct"] for k, v in dbc_tool.busload(dbc).items()}.get(system)
        res["bus_load_dbc_pct"] = dbc_pct
        check(res["bus_load_pct"] is not None and dbc_pct is not None and
              abs(res["bus_load_pct"] - dbc_pct) <= BUSLOAD_TOL and res["bus_load_pct"] <= 50.0,
              "%s: measured bus load %s %% == DBC %s %% (+-%.1f), <= 50 %%" % (s, res["bus_load_pct"], dbc_pct, BUSLOAD_TOL))
        res["frames"] = ka.get("can_frames")
        res["loop_wall_max_us"] = ka.get("loop_wall_max_us")
        # 6. receive waits (can_hil --wait auto): a lockstep run spins on both sides when the
        # machine gives each side a CPU (the VM's vCPUs, or this process's CPUs natively)
        cpus = int(report.get("vm", {}).get("smp", "1")) if bus == "vm" else len(os.sched_getaffinity(0))
        res["cpus"] = cpus
        res["wait_spin"] = [kb.get("plant_wait_spin"), kb.get("node_wait_spin"), rtt.get("rtt_spin")]
        want = 1.0 if cpus >= 2 else 0.0
        check(res["wait_spin"] == [want] * 3, "%s: with %d CPUs the lockstep waits %s (plant, node, rtt: %s)" %
              (s, cpus, "spin" if want else "block", res["wait_spin"]))
        report["scenarios"][s] = res

    # ---- 4. fault matrix --------------------------------------------------------------------
    for s in [x for x in FAULT_SCEN if x in scen]:
        for name, spec, kind in FAULTS:
            d = os.path.join(out, "fault", s, name)
            r = {"spec": spec, "kind": kind}
            k = kv(os.path.join(d, "summary_can.txt"))
            r["bad_commands_plant"] = k.get("bad_commands")
            # every command frame in can.log decoded: range / NaN / DLC, and zero in every
            # period the node reports safe
            cmds = commands_by_period(dbc, os.path.join(d, "can.log"))
            bad = sum(1 for frames in cmds.values() for _, _, pr in frames if pr)
            r["command_frames"] = sum(len(frames) for frames in cmds.values())
            r["invalid_commands_on_bus"] = bad
            safe = node_safe(os.path.join(d, "node.csv"))
            r["nonzero_while_safe"] = nonzero_while_safe(cmds, safe)[:10]
            periods = sorted(safe)
            first_safe = next((p for p in periods if p >= W0 and safe[p]), None)
            r["safe_periods"] = sum(1 for p in periods if safe[p])
            r["first_safe_after_start"] = None if first_safe is None else first_safe - W0
            end = W0 + WL
            tail = [p for p in periods if p >= end]
            rec = next((p for p in tail if not safe[p] and all(not safe[q] for q in tail if q >= p)), None)
            r["recovered_after_end"] = None if rec is None else rec - end
            # maximal runs of safe periods (random loss has no window: these are what it did)
            runs, cur = [], 0
            for p in periods:
                if safe[p]:
                    cur += 1
                elif cur:
                    runs.append(cur)
                    cur = 0
            r["safe_runs"] = runs + ([cur] if cur else [])
            r["ends_safe"] = bool(periods) and safe[periods[-1]]
            ok = (r["command_frames"] > 0 and bad == 0 and (k.get("bad_commands", 1) == 0) and len(periods) > 0
                  and not r["nonzero_while_safe"])
            if kind == "data":
                ok = ok and first_safe is not None and first_safe - W0 <= N_BAD - 1 and rec is not None and rec - end <= 3
            elif kind == "harmless":
                ok = ok and r["safe_periods"] == 0
            else:
                # random loss: a gap of up to N - 1 periods rides through, N consecutive bad ones
                # make the loop safe until its first good period, an intermittent trip holds it
                # for the counter's 12 good periods: every safe run ends, none outlasts 12 + N
                ok = ok and not r["ends_safe"] and all(n <= 12 + N_BAD for n in r["safe_runs"])
            if name == "ifdown":
                # the plant holds each of the WL down periods for the tick + 2 ms: the run
                # cannot be shorter than the window
                r["wall_s"] = k.get("wall_s")
                ok = ok and (k.get("wall_s") or 0) >= 0.95 * WL * (FAULT_TICK_MS + 2) / 1000.0
            r["pass"] = ok
            check(ok, "fault %s x %s" % (name, s))
            report["faults"].setdefault(s, {})[name] = r

    for s in rt:
        d = os.path.join(out, "rt", s)
        k = kv(os.path.join(d, "summary_can.txt"))
        cmds = commands_by_period(dbc, os.path.join(d, "can.log"))
        invalid = sum(1 for frames in cmds.values() for _, _, pr in frames if pr)
        nz = nonzero_while_safe(cmds, node_safe(os.path.join(d, "node.csv")), LAG_WINDOW)
        report["realtime"][s] = {"missed_periods": k.get("missed_periods"), "x_realtime": k.get("x_realtime"),
                                 "loop_wall_max_us": k.get("loop_wall_max_us"), "loop_max_us": k.get("loop_max_us"),
                                 "frames": k.get("can_frames"), "command_frames": sum(len(f) for f in cmds.values()),
                                 "invalid_commands_on_bus": invalid, "nonzero_while_safe": nz[:10]}
        # Asserted: the run completed (its summary and trace written), the plant saw no invalid
        # command, and no command left the node while it was safe. Not asserted: the deadlines
        # and the control result that depends on them (reported; under TCG they measure the
        # emulator's scheduling of two processes on one vCPU: 734 of 1000 missed once).
        report["realtime"][s]["control_ok"] = k.get("ok") == 1.0
        report["realtime"][s]["wait_spin"] = [k.get("plant_wait_spin"), k.get("node_wait_spin")]
        check(report["realtime"][s]["wait_spin"] == [0.0, 0.0], "realtime %s: receive waits block (plant, node: %s)" %
              (s, report["realtime"][s]["wait_spin"]))
        check("ok" in k and os.path.exists(os.path.join(d, "trace.csv")) and (k.get("can_frames") or 0) > 0
              and k.get("bad_commands", 1) == 0 and invalid == 0 and not nz,
              "realtime %s: completed, valid commands, zero while safe" % s)

    report["process"] = {}
    if PROC_SCEN in scen:
        for kind, mode, dur, opt in PROC:
            r = check_process(os.path.join(out, "proc", kind, mode), kind, mode, RATE_HZ[scen[PROC_SCEN][0]])
            r["option"] = opt
            report["process"]["%s/%s" % (kind, mode)] = r
            check(r["pass"], "process %s x %s: %s" % (kind, mode, "; ".join(r["why"])))

    report["failures"] = failures
    json.dump(report, open(os.path.join(out, "report.json"), "w"), indent=1)
    md = ["# CAN HIL suite: %s (%.0f s)" % (where, elapsed), "",
          "| scenario | trace == inproc | can.log identical | capture frames / problems | capture == trace (missing) | x real time | bus load % (DBC) | loop max us |",
          "|---|---|---|---|---|---|---|---|"]
    for s, r in report["scenarios"].items():
        md.append("| %s | %s%s | %s | %s / %s | %s (%s) | %.2f | %.1f (%.1f) | %.0f |" % (
            s, "yes" if r.get("trace_identical") else "NO",
            (" (not over CAN: %s)" % ",".join(r["not_over_can"])) if r.get("not_over_can") else "",
            "yes" if r.get("canlog_identical") else "NO", r.get("capture_frames"), r.get("capture_problems"),
            r.get("capture_matches_trace"), r.get("capture_missing"), r.get("x_realtime") or 0, r.get("bus_load_pct") or 0,
            r.get("bus_load_dbc_pct") or 0, r.get("loop_wall_max_us") or 0))
    md += ["", "Lockstep throughput (run b, no capture) beside the raw round trip of the same frames in the same "
           "machine (`can_hil rtt`: sensors + SYNC out, commands back, no codec, logs or CSV); CPU per period of "
           "each process (user + system, of it system) from getrusage; wall per period includes start-up; waits: "
           "the receive waits of both (`--wait auto`: spin with a CPU per side, else block).", "",
           "| scenario | x real time | wall us / period | raw round trip us (x real time) | plant CPU us (sys) | node CPU us (sys) | waits (CPUs) |",
           "|---|---|---|---|---|---|---|"]
    f0 = lambda v, f="%.0f": (f % v) if isinstance(v, (int, float)) else "-"
    for s, r in report["scenarios"].items():
        md.append("| %s | %s | %s | %s (%s) | %s (%s) | %s (%s) | %s (%s) |" % (
            s, f0(r.get("x_realtime"), "%.2f"), f0(r.get("period_wall_us")), f0(r.get("rtt_wall_mean_us")),
            f0(r.get("rtt_x_realtime"), "%.2f"), f0(r.get("plant_cpu_us")), f0(r.get("plant_sys_us")),
            f0(r.get("node_cpu_us")), f0(r.get("node_sys_us")),
            "spin" if r.get("wait_spin") == [1.0] * 3 else "block" if r.get("wait_spin") == [0.0] * 3 else r.get("wait_spin"),
            r.get("cpus")))
    md += ["", "Fault window: periods [%d, %d), N = %d; runs %d periods lockstep (UUV 400 Hz: 1.0 s, others 0.4 s)." % (
        W0, W0 + WL, N_BAD, FPERIODS), "",
           "| system | fault | invalid cmds on bus | safe periods | safe after start | recovered after end | pass |",
           "|---|---|---|---|---|---|---|"]
    for s, fs in report["faults"].items():
        for name, r in fs.items():
            md.append("| %s | %s | %s | %s | %s | %s | %s |" % (
                s, r["spec"], r["invalid_commands_on_bus"], r["safe_periods"], r["first_safe_after_start"],
                r["recovered_after_end"], "PASS" if r["pass"] else "FAIL"))
    md += ["", "| realtime (1/dt) | missed deadlines | x real time | loop wall max us | frames |", "|---|---|---|---|---|"]
    for s, r in report["realtime"].items():
        md.append("| %s | %s | %s | %s | %s |" % (s, r["missed_periods"], r["x_realtime"], r["loop_wall_max_us"], r["frames"]))
    md += ["", "Process faults (%s; killed at period %d; lost = the 4th period without commands):" % (PROC_SCEN, PK), "",
           "| fault / mode | killed | detected at period | actuators zero from | plant rc / node rc | rejoin period | figures | pass |",
           "|---|---|---|---|---|---|---|---|"]
    for name, r in report["process"].items():
        if r["fault"] == "plant_kill":
            fig = "last SYNC %s, safe %s ms after it (bound %s), %s ms after the kill" % (
                r.get("last_sync"), r.get("safe_after_sync_ms"), r.get("bound_ms"), r.get("safe_after_kill_ms"))
            killed = "plant @ %s" % r.get("killed_at")
        else:
            fig = "plant period at kill %s, lost events %s, no commands %s, zero %s" % (
                r.get("plant_period_at_kill"), r.get("lost_events"), r.get("missing_periods"), r.get("zero_periods"))
            killed = "node @ %s" % r.get("killed_at")
        md.append("| %s | %s | %s | %s | %s / %s | %s | %s | %s |" % (
            name, killed, r.get("detected_at"), r.get("zero_from"), r.get("plant_rc"), r.get("node_rc"), r.get("rejoin"), fig,
            "PASS" if r["pass"] else "FAIL: " + "; ".join(r["why"])))
    md += ["", "failures: %s" % (", ".join(failures) if failures else "none")]
    open(os.path.join(out, "report.md"), "w").write("\n".join(md) + "\n")
    print("\n".join(md))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
