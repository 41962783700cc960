#!/usr/bin/python3
"""Side-by-side figures of the five host scenarios with the double, float and fixed controllers.

  compare_runs.py <root>     (expects <root>/<scenario>-<scalar>/{summary.json,trace.csv},
                              written by `hil run <scenario> --out <root>/<scenario>-<scalar>
                              --scalar <scalar>`)

Prints, per scenario: pass flag and headline metrics per scalar; the max over the run of
|command(float or fixed) - command(double)| for each actuator column of trace.csv (closed
loop: the runs may diverge); and the range of every trace column in the double run (the
ranges the Q formats are chosen from).
"""
import json
import sys

import numpy as np

SCEN = {
    "robot-vfc": (["contour_err_max_last_window_m", "lap_time_s"], ["tau1", "tau2"]),
    "robot-nf": (["final_error_m", "min_clearance_m", "t_reach_goal_s"], ["tau1", "tau2"]),
    "wing-u20": (["settle_alpha_s", "settle_h_s", "max_abs_beta_rad"], ["u"]),
    "wing-u15-lco": (["suppression_time_s", "lco_amplitude_rad", "max_abs_beta_rad"], ["u"]),
    "uuv-track": (["ss_max_ep_m", "entry_s", "max_ep_m"], ["u1", "tx", "ty", "tz"]),
}
root = sys.argv[1]
ranges = "--ranges" in sys.argv
for scen, (metrics, cmds) in SCEN.items():
    runs = {}
    for s in ("double", "float", "fixed"):
        d = f"{root}/{scen}-{s}"
        try:
            runs[s] = (json.load(open(d + "/summary.json")), np.genfromtxt(d + "/trace.csv", delimiter=",", names=True))
        except OSError:
            pass
    if "double" not in runs:
        continue
    print(f"## {scen}")
    print("| scalar | pass | " + " | ".join(metrics) + " |")
    print("|---|---|" + "---|" * len(metrics))
    for s, (js, _) in runs.items():
        vals = " | ".join(f"{js['metrics'].get(m, float('nan')):.4g}" for m in metrics)
        print(f"| {s} | {'yes' if js['ok'] else 'NO'} | {vals} |")
    td = runs["double"][1]
    for s in ("float", "fixed"):
        if s in runs:
            tr = runs[s][1]
            n = min(len(td), len(tr))
            devs = ", ".join(f"{c} {np.max(np.abs(tr[c][:n] - td[c][:n])):.4g}" for c in cmds)
            print(f"max |{s} - double| commands over {n} periods: {devs}")
    if ranges:
        print("| column | min | max | min nonzero abs |")
        print("|---|---|---|---|")
        for c in td.dtype.names:
            x = td[c]
            nz = np.abs(x[x != 0])
            print(f"| {c} | {x.min():.4g} | {x.max():.4g} | {nz.min() if nz.size else 0:.3g} |")
    print()
