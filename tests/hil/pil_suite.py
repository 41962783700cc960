#!/usr/bin/python3
"""Processor-in-the-loop suite: the flash images themselves (firmware/images, built by the
cortex-m4f and cortex-m3 trees) close the loop over SocketCAN -- the plant in the CAN VM on the
kernel's slcan interface, the image under qemu-system-arm -icount shift=0 on the other end of a
serial line (can_hil run <scenario> --bus pil) -- and each run is held against the in-process run
of the same scenario with the same scalar:

  1. the run completes: every period exchanged, no command rejected by the plant, the image
     exits 0 with its end report;
  2. no safe period (the node has valid data from its first period on);
  3. the command trace and the plant state within the tolerances below of the in-process run;
  4. the image's closed-loop worst step (its own SysTick count, instructions) within the
     instruction budget file of its board;
  5. every frame of can.log decodes against the DBC (known id, right DLC, in range), and
     every command frame follows a SYNC.

Tolerances:
  fixed -- 0 for commands, plant state and headline: the fixed-point arithmetic is integer on
           both sides (no libm involved), so the M3 image and the host must agree to the bit.
  float -- the M4F image computes with newlib's float libm and GCC's contraction of a*b+c
           into VFMA (one rounding instead of two), the host with glibc and SSE without FMA.
           Those last-bit differences are roundings of the same kind as the ones between the
           host's own float and double runs, and a controller amplifies them the same way (the
           wing's float controller departs from its double run by 7 mrad, the UUV's chattering
           torques by 1.2e5 N*m). So each quantity's bound is 1.5 x the host's own float-vs-double
           difference of it over the same window, and at least 5 LSB for a command and 1e-4
           (rad, m) for a state. A PIL run outside that bound differs from the host by more
           than precision alone explains. (robot-vfc: 1 LSB and 1.2e-5 measured.)

Fault runs (--fault-runs scenario:scalar:duration:periods:down_s): the image is killed (its
emulator gets SIGTERM: no last frame) once it has served `periods` periods and a fresh image is
started down_s seconds later on the same line, as after a reset. Checks:
  6. the plant reports the node lost exactly once, in the (hold + 1) = 4th period without its
     commands (the drive watchdog: the last good command held for 3 periods, then zero);
  7. the applied command is the last good one while held and zero from the loss until the node
     answers again;
  8. the restarted image rejoins at the next SYNC it sees: it serves every period from its
     first answer to the end of the run (its own period count), none of them safe.

  pil_suite.py BUILD_DIR OUT_DIR --runs scenario:scalar:duration[,...]
                                 [--fault-runs scenario:scalar:duration:periods:down_s[,...]]
Writes OUT_DIR/report.md and report.json; exit 1 on any failed check.
"""
import csv as csvmod
import json
import math
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(SRC, "hal", "can"))
import dbc_tool  # noqa: E402
from hil_suite import kv  # noqa: E402  (result/summary key-value files, as the HIL suite reads them)

# scenario -> (command columns with their LSB, state columns, headline column, reduction)
# system -> (applied command columns with their LSB, plant state columns, headline column:
# its max |.| over the run)
SYSTEMS = {
    "robot": (dict(tau1=1e-3, tau2=1e-3), ["q1", "q2", "qd1", "qd2"], "contour_err"),
    "wing": (dict(u=1e-6), ["h", "alpha", "beta"], "alpha"),
    "uuv": (dict(u1=0.1, tx=1e-2, ty=1e-2, tz=1e-2), ["px", "py", "pz"], "ep_norm"),
}
BUDGETS = {"float": "instructions.json", "fixed": "instructions_m3.json"}
FLOOR_LSB, FLOOR_STATE, FLOAT_FACTOR = 5, 1e-4, 1.5


def col_diff(ha, a, hb, b, c, n):
    ia, ib = ha.index(c), hb.index(c)
    return max(abs(a[i][ia] - b[i][ib]) for i in range(n))


def headline(h, rows, c, n):
    i = h.index(c)
    return max(abs(rows[k][i]) for k in range(n))


def table(path):
    with open(path) as f:
        r = list(csvmod.reader(f))
    return r[0], [[float(x) for x in row] for row in r[1:]]


def check_log(dbc, path):
    """(frames, problems): every frame decodes; command frames only after a SYNC."""
    n, probs, synced = 0, [], False
    for line in open(path):
        p = dbc_tool.parse_log_line(line)
        if p is None:
            probs.append("unparsable log line %r" % line[:60])
            continue
        n += 1
        _, _, cid, data = p
        m, vals, pr = dbc_tool.decode_frame(dbc, cid, data)
        probs += ["0x%03X: %s" % (cid, x) for x in pr]
        if m is not None and m.name.endswith("_SYNC"):
            synced = True
        elif 0x10 <= (cid & 0x1F) < 0x18 and not synced:
            probs.append("command frame 0x%03X before any SYNC" % cid)
    return n, probs


def late_periods(path, late_frames):
    """Periods answered late: the plant's late command frames over the command messages per period
    (the distinct command ids on the bus)."""
    ids = set()
    try:
        for line in open(path):
            p = dbc_tool.parse_log_line(line)
            if p is not None and 0x10 <= (p[2] & 0x1F) < 0x18:
                ids.add(p[2])
    except OSError:
        return 0
    return int(late_frames) // len(ids) if ids else 0


def run(cmd, log, timeout):
    with open(log, "w") as f:
        return subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, timeout=timeout).returncode


def main():
    a = sys.argv[1:]
    if len(a) < 4 or a[2] != "--runs":
        print(__doc__)
        return 2
    build, out, runs = a[0], a[1], [r.split(":") for r in a[3].split(",")]
    fault_runs = [r.split(":") for r in a[5].split(",")] if len(a) >= 6 and a[4] == "--fault-runs" else []
    os.makedirs(out, exist_ok=True)
    can_hil = os.path.join(build, "sim_host", "can", "can_hil")
    hil = os.path.join(build, "sim_host", "hil", "hil")
    dbc = dbc_tool.parse(os.path.join(SRC, "hal", "can", "lonkar.dbc"))
    rows, fails = [], []
    for scen, scalar, dur in runs:
        system = scen.split("-")[0]
        cmds, states, head = SYSTEMS[system]
        tag = "%s-%s" % (scen, scalar)
        d_pil, d_in = os.path.join(out, tag + "-pil"), os.path.join(out, tag + "-inproc")
        t0 = time.monotonic()
        rc_in = run([hil, "run", scen, "--bus", "inproc", "--scalar", scalar, "--duration", dur, "--out", d_in,
                     "--no-plots"], d_in + ".log", 600)
        d_dbl = os.path.join(out, "%s-double-inproc" % scen)
        if scalar == "float":
            run([hil, "run", scen, "--bus", "inproc", "--scalar", "double", "--duration", dur, "--out", d_dbl,
                 "--no-plots"], d_dbl + ".log", 600)
        rc = run([can_hil, "run", scen, "--bus", "pil", "--scalar", scalar, "--duration", dur, "--out", d_pil,
                  "--no-plots"], d_pil + ".log", 900)
        wall = time.monotonic() - t0
        f = []
        s = kv(os.path.join(d_pil, "summary_can.txt"))
        if s.get("ok") != 1.0:
            f.append("PIL run failed (rc %d): %s" % (rc, s.get("headline", open(d_pil + ".log").read()[-300:])))
        for k, want in (("missed_periods", 0), ("bad_commands", 0), ("pil_image_rc", 0), ("pil_node_safe", 0)):
            if s.get(k) != want:
                f.append("%s = %s (expected %s)" % (k, s.get(k), want))
        dmax, smax, hd, tol = {}, 0.0, float("nan"), {}
        try:
            hp, p = table(os.path.join(d_pil, "trace.csv"))
            hi, q = table(os.path.join(d_in, "trace.csv"))
            if len(p) != len(q):
                f.append("PIL trace has %d rows, in-process %d" % (len(p), len(q)))
            n = min(len(p), len(q))
            if scalar == "float":
                hd_, dd = table(os.path.join(d_dbl, "trace.csv"))
                n = min(n, len(dd))
                fd = lambda c: col_diff(hi, q, hd_, dd, c, n)  # noqa: E731 (host float vs double)
            for c, lsb in cmds.items():
                dmax[c] = col_diff(hp, p, hi, q, c, n) / lsb
                tol[c] = 0.0 if scalar == "fixed" else max(FLOOR_LSB, FLOAT_FACTOR * fd(c) / lsb)
                if not dmax[c] <= tol[c] + 1e-6:
                    f.append("command %s differs by %.4g LSB (tolerance %.4g)" % (c, dmax[c], tol[c]))
            smax = max(col_diff(hp, p, hi, q, c, n) for c in states)
            tol["state"] = 0.0 if scalar == "fixed" else max(FLOOR_STATE, FLOAT_FACTOR * max(fd(c) for c in states))
            if not smax <= tol["state"]:
                f.append("plant state differs by %.3g (tolerance %.3g)" % (smax, tol["state"]))
            hp_v, hq_v = headline(hp, p, head, n), headline(hi, q, head, n)
            hd = abs(hp_v - hq_v)
            tol["headline"] = 0.0 if scalar == "fixed" else max(
                FLOOR_STATE, FLOAT_FACTOR * abs(headline(hi, q, head, n) - headline(hd_, dd, head, n)))
            if not hd <= tol["headline"]:
                f.append("headline max|%s| %.9g vs in-process %.9g (tolerance %.3g)" % (head, hp_v, hq_v, tol["headline"]))
        except (OSError, ValueError, IndexError) as e:
            f.append("trace comparison impossible: %s" % e)
        budgets = json.load(open(os.path.join(SRC, "toolchain", "budgets", BUDGETS[scalar])))
        step_max = s.get("pil_phase_step_max", float("nan"))
        budget = budgets.get(scen, {}).get("step")
        if budget is None:
            f.append("no step budget for %s in toolchain/budgets/%s" % (scen, BUDGETS[scalar]))
        elif not step_max <= budget:
            f.append("closed-loop worst step %s instructions > budget %d" % (step_max, budget))
        frames, probs = check_log(dbc, os.path.join(d_pil, "can.log")) if os.path.exists(
            os.path.join(d_pil, "can.log")) else (0, ["no can.log"])
        f += probs[:5]
        sim_s = s.get("sim_time_s", 0.0)
        row = dict(scenario=scen, scalar=scalar, board="mps2-an385" if scalar == "fixed" else "mps2-an386",
                   periods=s.get("periods"),
                   safe=s.get("pil_node_safe"), cmd_max_lsb=dmax, state_max=smax, headline_diff=hd, tolerances=tol,
                   step_max=step_max, step_mean=s.get("pil_phase_step_mean"), budget=budget,
                   total_max=s.get("pil_phase_total_max"), frames=frames,
                   uart_rx_bytes=s.get("pil_uart_rx_bytes"), uart_tx_bytes=s.get("pil_uart_tx_bytes"),
                   wall_s=s.get("pil_wall_s"), x_realtime=sim_s / s["pil_wall_s"] if s.get("pil_wall_s") else 0,
                   inproc_rc=rc_in, suite_wall_s=wall, failures=f)
        rows.append(row)
        print("%s %s (%s): %s" % ("PASS" if not f else "FAIL", scen, scalar, "; ".join(f) if f else
              "max|dcmd| %s LSB (tolerance %s), state %.2g (%.2g), headline %.3g (%.3g), step max %s (budget %s) "
              "instructions, %d frames, %.1f s wall" %
              ({k: round(v, 2) for k, v in dmax.items()}, {k: round(tol[k], 1) for k in dmax}, smax,
               tol.get("state", 0), hd, tol.get("headline", 0), step_max, budget, frames, row["wall_s"] or 0)))
        sys.stdout.flush()
        fails += ["%s %s: %s" % (scen, scalar, x) for x in f]
    with open(os.path.join(out, "report.json"), "w") as fh:
        json.dump(rows, fh, indent=1, default=str)
    with open(os.path.join(out, "report.md"), "w") as fh:
        fh.write("| scenario | scalar | periods | safe | max abs dcmd [LSB] | max abs dstate | step max / mean "
                 "[insn] | budget | frames | UART rx/tx [B] | wall [s] | x real time |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            fh.write("| %s | %s | %s | %s | %s | %.2g | %s / %s | %s | %s | %s / %s | %.1f | %.3f |\n" % (
                r["scenario"], r["scalar"], r["periods"], r["safe"],
                ", ".join("%s %.0f" % (k, v) for k, v in r["cmd_max_lsb"].items()), r["state_max"],
                r["step_max"], r["step_mean"], r["budget"], r["frames"], r["uart_rx_bytes"], r["uart_tx_bytes"],
                r["wall_s"] or 0, r["x_realtime"]))
    for scen, scalar, dur, kill_p, down_s in fault_runs:
        system = scen.split("-")[0]
        cmds = list(SYSTEMS[system][0])
        d = os.path.join(out, "%s-%s-restart" % (scen, scalar))
        run([can_hil, "run", scen, "--bus", "pil", "--scalar", scalar, "--duration", dur, "--out", d, "--no-plots",
             "--pil-restart", "%s:%s" % (kill_p, down_s)], d + ".log", 1500)
        s = kv(os.path.join(d, "summary_can.txt"))
        f = []
        if s.get("ok") != 1.0:
            f.append("run failed: %s" % s.get("headline"))
        lost, last, rejoin = (s.get("node_lost_first_period", -1), s.get("node_last_answer_before_loss", -1),
                              s.get("node_rejoined_period", -1))
        if s.get("node_lost_events") != 1.0:
            f.append("node lost %s times (expected once)" % s.get("node_lost_events"))
        if not (last >= 0 and lost - last == 4):
            f.append("node lost in period %s, %s periods after its last answer %s (expected 4)" % (lost, lost - last, last))
        try:
            h, tr = table(os.path.join(d, "trace.csv"))
            held = [tuple(tr[int(k)][h.index(c)] for c in cmds) for k in range(int(last), int(lost))]
            if any(x != held[0] for x in held):
                f.append("command not held at the last good one in periods %d..%d" % (last, lost - 1))
            zero = [k for k in range(int(lost), int(rejoin)) if any(tr[k][h.index(c)] != 0 for c in cmds)]
            if zero or rejoin <= lost:
                f.append("command not zero while the node was lost (periods %s), rejoined %s" % (zero[:5], rejoin))
            total = len(tr)
        except (OSError, ValueError, IndexError) as e:
            f.append("trace: %s" % e)
            total = 0
        served = s.get("pil_node_periods", -1)
        # The image runs a period for every SYNC it receives; the plant counts it rejoined at the
        # first one answered in time. Periods it answered before that, too late, are on the bus
        # as late command frames: they are the only allowed excess.
        late = late_periods(os.path.join(d, "can.log"), s.get("late_frames", 0))
        if not total - rejoin <= served <= total - rejoin + late:
            f.append("the restarted image served %s periods; the run had %s after its first answer in %s "
                     "and %s answered late before it" % (served, total - rejoin, rejoin, late))
        if s.get("pil_node_safe") != 0.0:
            f.append("the restarted image was safe in %s periods" % s.get("pil_node_safe"))
        print("%s %s (%s) restart: %s" % ("PASS" if not f else "FAIL", scen, scalar, "; ".join(f) if f else
              "last answer %d, lost in %d (4th period without commands), held 3 then zero, rejoined in %d, "
              "restarted image served %d periods" % (last, lost, rejoin, served)))
        rows_f = dict(scenario=scen, scalar=scalar, last_answer=last, lost=lost, rejoined=rejoin, served=served,
                      killed_at_s=s.get("pil_killed_at_s"), restarted_at_s=s.get("pil_restarted_at_s"), failures=f)
        with open(os.path.join(out, "restart-%s-%s.json" % (scen, scalar)), "w") as fh:
            json.dump(rows_f, fh, indent=1)
        fails += ["%s %s restart: %s" % (scen, scalar, x) for x in f]
    for x in fails:
        print("FAIL", x)
    print("pil suite: %d runs, %d failures" % (len(rows), len(fails)))
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
