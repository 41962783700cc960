#!/usr/bin/python3
"""One self-contained page of a `hil demo` run: DIR/demo.json and the run directories ->
DIR/report.html. Every image is embedded as a data: URI (the page needs no network and no
file beside it); the figures this script draws itself (loop times, bus load) are drawn with
matplotlib into memory.

  report.py DIR

Sections: the summary table (every run, the CAN windows, the PIL run), the scenarios with
their plots under the thesis figure numbers (robot figs 2.2-2.8, wing 3.2-3.4, uuv 4.1;
docs/robot.md, docs/wing.md, docs/uuv.md), double / float / fixed side by side for the
scenarios the demo runs in all three scalars, loop time per node and phase (timing.json of
the in-process runs in ns of host wall time, of the CAN node, of the flash image in
instructions), bus load per system.
"""
import base64
import html
import io
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# PNG name -> thesis figure it reproduces (the plot scripts' docstrings and docs/<system>.md)
THESIS_FIGS = {
    "fig2_2_trajectory.png": "Fig. 2.2 end effector vs desired contour",
    "fig2_3_tracking_errors.png": "Fig. 2.3 velocity-field tracking error and contour error",
    "fig2_4_estimates.png": "Fig. 2.4 parameter estimates (VFC)",
    "fig2_5_torques.png": "Fig. 2.5 joint torques (VFC)",
    "fig2_6_trajectory.png": "Fig. 2.6 path among the obstacles (NF)",
    "fig2_7_estimates.png": "Fig. 2.7 parameter estimates (NF)",
    "fig2_8_torques.png": "Fig. 2.8 joint torques (NF)",
    "wing_states.png": "Fig. 3.2 plunge, pitch, flap",
    "wing_pitch.png": "Fig. 3.3 pitch time history",
    "wing_phase.png": "Fig. 3.4 pitch phase portrait",
    "ep.png": "Fig. 4.1 position tracking error",
}
# The figure each system's side-by-side row shows in double, float and fixed.
SIDE_BY_SIDE = {"robot": "fig2_3_tracking_errors.png", "wing": "wing_states.png", "uuv": "ep.png"}
# The scenarios whose loop-time bars the report draws (every run is in its table).
SIDE_BY_SIDE_SCEN = ("robot-vfc", "wing-u20", "uuv-track")

CSS = """
body{font-family:sans-serif;margin:1.5em;max-width:1400px;color:#222}
table{border-collapse:collapse;margin:0.5em 0 1.2em}
td,th{border:1px solid #bbb;padding:2px 6px;font-size:13px;text-align:left;vertical-align:top}
th{background:#eee}
.PASS{color:#070;font-weight:bold}.FAIL{color:#b00;font-weight:bold}
figure{display:inline-block;margin:4px;vertical-align:top}
figure img{width:440px;border:1px solid #ddd}
figcaption{font-size:12px;max-width:440px}
.sbs img{width:380px}
.sbs figcaption{max-width:380px}
h2{border-bottom:2px solid #ccc;margin-top:1.6em}
code{background:#f4f4f4}
"""


def esc(x):
    return html.escape(str(x))


def png_uri(data):
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


def file_uri(path):
    with open(path, "rb") as f:
        return png_uri(f.read())


def fig_uri(fig):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    return png_uri(buf.getvalue())


def fmt(v, f="%.1f"):
    if v is None or (isinstance(v, float) and v != v):
        return "-"
    return f % v if isinstance(v, (int, float)) else esc(v)


def pngs(d):
    """Every PNG under run directory d (side-by-side scenarios keep theirs in subdirectories),
    the thesis figures first."""
    out = []
    for root, dirs, files in os.walk(d):
        dirs.sort()
        for f in sorted(files):
            if f.endswith(".png"):
                out.append(os.path.join(root, f))
    return sorted(out, key=lambda p: (os.path.basename(p) not in THESIS_FIGS, os.path.relpath(p, d)))


def caption(d, p):
    rel = os.path.relpath(p, d)
    fig = THESIS_FIGS.get(os.path.basename(p))
    return ("<b>%s</b> &mdash; " % esc(fig) if fig else "") + "<code>%s</code>" % esc(rel)


def phases_of(t):
    """(node, clock unit, {phase: (mean, p99, max)}) per node of a timing.json (schema
    lonkar-timing-2, the one writer sim_host/common/include/sim/timing_json.hpp). A node whose
    loop clock is null (lockstep over CAN) is shown by its host wall time per period."""
    rows = []
    for n in t.get("nodes", []):
        unit = n.get("unit", "ns")
        what = "instructions" if unit == "instructions" else "%s (host wall)" % unit
        name = n.get("node", "?")
        if n.get("mode") == "pil":
            name = "image on %s" % n.get("board", "?")
        phases = n.get("phases", {})
        if "wall" in n and n.get("clock", "").startswith("null"):
            name, phases = "%s (%s)" % (name, n.get("mode", "?")), n["wall"]
        rows.append((name, what, {k: (v.get("mean"), v.get("p99_upper"), v.get("max")) for k, v in phases.items()}))
    return rows


def timing_figure(entries):
    """Bars of mean / p99 / max per phase, one panel per (run, node)."""
    n = len(entries)
    fig, axes = plt.subplots(1, n, figsize=(3.3 * n, 2.8), squeeze=False)
    for ax, (title, unit, ph) in zip(axes[0], entries):
        names = list(ph)
        x = range(len(names))
        for i, (lab, col) in enumerate((("mean", "#4a7"), ("p99", "#47a"), ("max", "#a44"))):
            ax.bar([k + (i - 1) * 0.27 for k in x], [ph[p][i] or 0 for p in names], 0.27, label=lab, color=col)
        ax.set_xticks(list(x))
        ax.set_xticklabels(names, fontsize=8)
        ax.set_yscale("log")
        ax.set_title(title, fontsize=8)
        ax.set_ylabel(unit, fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    return fig_uri(fig)


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    d = sys.argv[1]
    demo = json.load(open(os.path.join(d, "demo.json")))
    runs, can, pil = demo["runs"], demo["can"], demo["pil"]
    h = ["<!DOCTYPE html><html><head><meta charset='utf-8'><title>lonkar-fw demo</title><style>%s</style></head><body>" % CSS]
    ok_all = demo.get("failures", 1) == 0
    h.append("<h1>lonkar-fw demo <span class='%s'>%s</span></h1>" % ("PASS" if ok_all else "FAIL", "PASS" if ok_all else "FAIL"))
    h.append("<p>%d in-process runs, %d CAN windows of %g s (bus %s), PIL: %s. Wall time %.0f s with %d runs at a time"
             "%s. Outputs in <code>%s</code>.</p>" % (
                 len(runs), len(can), demo.get("can_window_s", 0), esc(demo.get("bus")),
                 "ran" if pil.get("ran") else esc(pil.get("reason", "not run")), demo.get("wall_s", 0), demo.get("jobs", 1),
                 "; every in-process run shortened to %g s" % demo["duration_s"] if demo.get("duration_s", -1) > 0 else "",
                 esc(demo.get("out"))))

    # ---- summary ----
    h.append("<h2 id='summary'>Summary</h2><table><tr><th>scenario</th><th>scalar</th><th>bus</th><th>result</th>"
             "<th>sim s</th><th>wall s</th><th>headline</th></tr>")
    for r in runs:
        res = "PASS" if r["ok"] else "FAIL"
        h.append("<tr><td><a href='#%s'>%s</a></td><td>%s</td><td>inproc</td><td class='%s'>%s</td><td>%s</td><td>%s</td>"
                 "<td>%s</td></tr>" % (esc(r["scenario"]), esc(r["scenario"]), esc(r["scalar"]), res, res,
                                       fmt(r["sim_s"] or None), fmt(r["wall_s"]), esc(r["headline"])))
    h.append("</table>")
    if can:
        h.append("<h3 id='can'>Over CAN: the first %g s of each system, row for row against the in-process trace</h3>"
                 "<table><tr><th>scenario</th><th>bus</th><th>accelerator</th><th>result</th><th>rows</th><th>trace</th>"
                 "<th>frames</th><th>bus load %%</th><th>loop max us (wall)</th><th>not over CAN (nan)</th><th>run wall s</th></tr>"
                 % demo.get("can_window_s", 0))
        for c in can:
            res = "PASS" if c["ok"] else "FAIL"
            tr = "byte-equal" if c["trace_identical"] else "differs at line %s %s" % (c["first_difference_line"], esc(c.get("note", "")))
            h.append("<tr><td>%s</td><td>%s</td><td>%s</td><td class='%s'>%s</td><td>%s</td><td>%s</td><td>%s</td><td>%s</td>"
                     "<td>%s</td><td>%s</td><td>%s</td></tr>" % (
                         esc(c["scenario"]), esc(c["bus"]), esc(c.get("vm_accel", "-")), res, res, c["rows"], tr,
                         fmt(c.get("can_frames"), "%.0f"), fmt(c.get("bus_load_pct")), fmt(c.get("loop_wall_max_us")),
                         esc(c.get("not_over_can") or "-"), fmt(c.get("wall_s"))))
        h.append("</table>")
    h.append("<h3 id='pil'>Processor in the loop</h3>")
    if pil.get("ran"):
        res = "PASS" if pil["ok"] else "FAIL"
        h.append("<table><tr><th>scenario</th><th>scalar</th><th>board</th><th>result</th><th>periods</th>"
                 "<th>max |&Delta;tau1|, |&Delta;tau2| [LSB]</th><th>max |&Delta;state|</th><th>safe periods</th>"
                 "<th>step max / mean [instructions]</th><th>bus load %%</th><th>wall s</th></tr>"
                 "<tr><td>%s</td><td>%s</td><td>%s</td><td class='%s'>%s</td><td>%s</td><td>%s / %s (tolerance %s)</td>"
                 "<td>%s (tolerance %g)</td><td>%s</td><td>%s / %s</td><td>%s</td><td>%s</td></tr></table>" % (
                     esc(pil["scenario"]), esc(pil["scalar"]), esc(pil["board"]), res, res, fmt(pil["periods"], "%.0f"),
                     fmt(pil["tau1_max_lsb"], "%.0f"), fmt(pil["tau2_max_lsb"], "%.0f"), fmt(pil["cmd_tol_lsb"], "%.0f"),
                     fmt(pil["state_max"], "%.2g"), pil["state_tol"], fmt(pil.get("pil_node_safe"), "%.0f"),
                     fmt(pil.get("pil_phase_step_max"), "%.0f"), fmt(pil.get("pil_phase_step_mean"), "%.0f"),
                     fmt(pil.get("bus_load_pct")), fmt(pil.get("pil_wall_s"))))
    else:
        h.append("<p>Not run: %s.</p>" % esc(pil.get("reason", "?")))

    # ---- double / float / fixed ----
    by = {(r["scenario"], r["scalar"]): r for r in runs}
    multi = [s for s in dict.fromkeys(r["scenario"] for r in runs) if (s, "float") in by or (s, "fixed") in by]
    if multi:
        h.append("<h2 id='scalars'>double / float / fixed side by side</h2>")
        for s in multi:
            sysname = by[(s, "double")]["system"] if (s, "double") in by else s.split("-")[0]
            name = SIDE_BY_SIDE.get(sysname)
            h.append("<h3>%s &mdash; %s</h3><div class='sbs'>" % (esc(s), esc(THESIS_FIGS.get(name, name))))
            for sc in ("double", "float", "fixed"):
                r = by.get((s, sc))
                if r is None:
                    continue
                p = os.path.join(d, r["dir"], name) if name else ""
                img = "<img src='%s' alt='%s %s'>" % (file_uri(p), esc(s), sc) if p and os.path.exists(p) else "<p>(no plot)</p>"
                h.append("<figure>%s<figcaption><b>%s</b>: %s</figcaption></figure>" % (img, sc, esc(r["headline"])))
            h.append("</div>")

    # ---- scenarios ----
    h.append("<h2 id='scenarios'>Scenarios (double, full length, in-process)</h2>")
    for r in runs:
        if r["scalar"] != "double":
            continue
        rd = os.path.join(d, r["dir"])
        h.append("<h3 id='%s'>%s <span class='%s'>%s</span></h3><p>%s</p>" % (
            esc(r["scenario"]), esc(r["scenario"]), "PASS" if r["ok"] else "FAIL", "PASS" if r["ok"] else "FAIL", esc(r["headline"])))
        ps = pngs(rd)
        if not ps:
            h.append("<p>(no plots)</p>")
        for p in ps:
            h.append("<figure><img src='%s' alt='%s'><figcaption>%s</figcaption></figure>" % (
                file_uri(p), esc(os.path.relpath(p, d)), caption(rd, p)))

    # ---- loop time ----
    h.append("<h2 id='timing'>Loop time per node and phase</h2><p>In-process and CAN runs: host wall time of the node's "
             "read / step / write (ns; the CAN node's lockstep clock is null, its run_once wall time is shown). Flash image: "
             "its SysTick under <code>qemu-system-arm -icount shift=0</code>, i.e. instructions.</p>")
    entries, rows = [], []
    sources = [(r["scenario"] + " inproc " + r["scalar"], os.path.join(d, r["dir"], "timing.json")) for r in runs]
    sources += [(c["scenario"] + " over " + c["bus"], os.path.join(d, c["dir"], "timing.json")) for c in can]
    if pil.get("ran"):
        sources.append(("robot-vfc PIL float", os.path.join(d, pil["dir"], "timing.json")))
    for label, p in sources:
        if not os.path.exists(p):
            continue
        for node, unit, ph in phases_of(json.load(open(p))):
            rows.append((label, node, unit, ph))
            if " inproc double" in label and label.split()[0] in SIDE_BY_SIDE_SCEN or " inproc" not in label:
                entries.append(("%s\n%s" % (label, node), unit, ph))
    if entries:
        h.append("<figure><img src='%s' alt='loop time'><figcaption>mean, p99, max per phase (log scale)</figcaption></figure>"
                 % timing_figure(entries))
    h.append("<table><tr><th>run</th><th>node</th><th>unit</th><th>phase</th><th>mean</th><th>p99</th><th>max</th></tr>")
    for label, node, unit, ph in rows:
        for k, (mean, p99, mx) in ph.items():
            h.append("<tr><td>%s</td><td>%s</td><td>%s</td><td>%s</td><td>%s</td><td>%s</td><td>%s</td></tr>" % (
                esc(label), esc(node), esc(unit), esc(k), fmt(mean, "%.0f"), fmt(p99, "%.0f"), fmt(mx, "%.0f")))
    h.append("</table>")

    # ---- bus load ----
    h.append("<h2 id='bus'>Bus load per system</h2>")
    loads = [(c["scenario"] + " (" + c["bus"] + ")", c.get("bus_load_pct")) for c in can]
    if pil.get("ran"):
        loads.append(("robot-vfc PIL (slcan)", pil.get("bus_load_pct")))
    loads = [(k, v) for k, v in loads if isinstance(v, (int, float)) and v == v]
    if loads:
        fig, ax = plt.subplots(figsize=(6, 2.4))
        ax.barh([k for k, _ in loads], [v for _, v in loads], color="#47a")
        ax.set_xlabel("worst-case bus load %")
        ax.set_xlim(0, 100)
        ax.tick_params(labelsize=8)
        fig.tight_layout()
        h.append("<figure><img src='%s' alt='bus load'><figcaption>bus load of each CAN run</figcaption></figure>" % fig_uri(fig))
    else:
        h.append("<p>No CAN run in this demo (--bus inproc).</p>")
    h.append("</body></html>\n")
    tmp = os.path.join(d, "report.html.tmp")
    with open(tmp, "w") as f:
        f.write("\n".join(h))
    os.replace(tmp, os.path.join(d, "report.html"))
    print("report: %s" % os.path.join(d, "report.html"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
