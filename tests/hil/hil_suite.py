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
  5. lockstep throughput (x real time) per system, realtime mode missed deadlines

  hil_suite.py BUILD_DIR OUT_DIR [--bus auto|vm|vcan:IF] [--quick] [--reuse]
Writes OUT_DIR/report.md and OUT_DIR/report.json; exit 1 on any failed check.
"""
import json
import os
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


def main():
    build, out = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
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
    # Tick timeout of the fault runs (lockstep): the node free-runs a period when no SYNC came
    # within it. 200 ms is ten times the longest lockstep period seen under TCG with the other
    # core busy (a 20 ms timeout free-ran spuriously there and turned a dup row safe). The
    # ifdown rows run with the default lockstep timeout (1 s), so the plant holds each down
    # period for 1.002 s -- the case a timespec overflow once cut short.
    for s in [x for x in FAULT_SCEN if x in scen]:
        for name, spec, _ in FAULTS:
            tick = "" if name == "ifdown" else " --tick-timeout-ms 200"
            cmds.append("can_hil run %s --out %s/fault/%s/%s --bus vcan:%s --no-plots --duration %g --fault %s%s" %
                        (s, guest_out, s, name, iface, FPERIODS / RATE_HZ[scen[s][0]], spec, tick))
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
        env = dict(os.environ, VM_TIMEOUT="2400")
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
        res["ok_run"] = check(ka.get("ok") == 1.0 or os.path.exists(os.path.join(d, "a", "trace.csv")), s + ": CAN run")
        # 1. trace identity
        try:
            ha, ra = csv(os.path.join(d, "a", "trace.csv"))
            hb, rb = csv(os.path.join(ref, "trace.csv"))
            skip = [i for i in range(len(ha)) if all(r[i] == "nan" for r in ra)]
            same = ha == hb and len(ra) == len(rb) and all(
                all(x[i] == y[i] for i in range(len(x)) if i not in skip) for x, y in zip(ra, rb))
            res["trace_identical"] = same
            res["trace_rows"] = len(ra)
            res["not_over_can"] = [ha[i] for i in skip]
        except (OSError, IndexError):
            res["trace_identical"] = False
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
        # 5. throughput + bus figures
        res["x_realtime"] = ka.get("x_realtime")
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
        report["scenarios"][s] = res

    # ---- 4. fault matrix --------------------------------------------------------------------
    for s in [x for x in FAULT_SCEN if x in scen]:
        for name, spec, kind in FAULTS:
            d = os.path.join(out, "fault", s, name)
            r = {"spec": spec, "kind": kind}
            k = kv(os.path.join(d, "summary_can.txt"))
            r["bad_commands_plant"] = k.get("bad_commands")
            # decode every command frame in can.log: range / NaN / DLC; zero while safe
            bad, cmd_frames = 0, 0
            cmd_by_period = {}
            if os.path.exists(os.path.join(d, "can.log")):
                for line in open(os.path.join(d, "can.log")):
                    p = dbc_tool.parse_log_line(line)
                    if p is None:
                        continue
                    _, _, cid, data = p
                    if (cid & 0x1F) < 0x10 or (cid & 0x1F) >= 0x18:
                        continue
                    m, vals, pr = dbc_tool.decode_frame(dbc, cid, data)
                    cmd_frames += 1
                    bad += bool(pr)
                    cmd_by_period.setdefault(int(vals.get("Counter", -1)), []).append(vals)
            r["command_frames"] = cmd_frames
            r["invalid_commands_on_bus"] = bad
            # safe state per period from the node
            safe = {}
            try:
                h, rows = csv(os.path.join(d, "node.csv"))
                ik, isafe = h.index("k"), h.index("safe")
                for row in rows:
                    safe[int(float(row[ik]))] = row[isafe] == "1"
            except (OSError, ValueError):
                pass
            periods = sorted(safe)
            first_safe = next((p for p in periods if p >= W0 and safe[p]), None)
            r["safe_periods"] = sum(1 for p in periods if safe[p])
            r["first_safe_after_start"] = None if first_safe is None else first_safe - W0
            end = W0 + WL
            tail = [p for p in periods if p >= end]
            rec = next((p for p in tail if not safe[p] and all(not safe[q] for q in tail if q >= p)), None)
            r["recovered_after_end"] = None if rec is None else rec - end
            ok = r["command_frames"] > 0 and bad == 0 and (k.get("bad_commands", 1) == 0)
            if kind == "data":
                ok = ok and first_safe is not None and first_safe - W0 <= N_BAD - 1 and rec is not None and rec - end <= 3
            elif kind == "harmless":
                ok = ok and r["safe_periods"] == 0
            else:  # random loss: short gaps ride through; a safe state only after N consecutive bad
                ok = ok and (rec is not None or r["safe_periods"] == 0)
            if name == "ifdown":
                # the plant holds each of the WL down periods for the node's default lockstep
                # tick + 2 ms (1.002 s): the run cannot be shorter than the window
                r["wall_s"] = k.get("wall_s")
                ok = ok and (k.get("wall_s") or 0) >= 0.95 * WL * 1.002
            r["pass"] = ok
            check(ok, "fault %s x %s" % (name, s))
            report["faults"].setdefault(s, {})[name] = r

    for s in rt:
        k = kv(os.path.join(out, "rt", s, "summary_can.txt"))
        report["realtime"][s] = {"missed_periods": k.get("missed_periods"), "x_realtime": k.get("x_realtime"),
                                 "loop_wall_max_us": k.get("loop_wall_max_us"), "loop_max_us": k.get("loop_max_us"),
                                 "frames": k.get("can_frames")}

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
    md += ["", "failures: %s" % (", ".join(failures) if failures else "none")]
    open(os.path.join(out, "report.md"), "w").write("\n".join(md) + "\n")
    print("\n".join(md))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
