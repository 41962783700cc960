#!/usr/bin/python3
"""Plots of a wing run (thesis figs 3.2-3.4): DIR/trace.csv -> DIR/*.png.
  wing_states.png   plunge, pitch, flap (fig 3.2)
  wing_pitch.png    pitch time history (fig 3.3)
  wing_phase.png    pitch phase portrait alpha vs alphadot (fig 3.4)
  wing_internals.png  e1, e2, V2, estimate norms
  wing_estimates.png  the logged estimates divided by their true values (1 = exact)
A directory without trace.csv whose subdirectories hold runs (a side-by-side scenario) gets
the plots above in each subdirectory and DIR/wing_compare.png overlaying them.
"""
import json
import os
import sys
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt


# logged estimate column -> (label, key of its true value in scenario.json "controller")
EST = [("th0_inv_beta2", "1/beta2", lambda c: 1.0 / c["beta2"]),
       ("th1_beta2", "beta2", lambda c: c["beta2"]),
       ("th1_beta3", "beta3", lambda c: c["beta3"]),
       ("th1_beta4", "beta4", lambda c: c["beta4"]),
       ("th1_theta2", "theta_2", lambda c: c["theta_true"][1]),
       ("th1_theta4", "theta_4", lambda c: c["theta_true"][3])]


def estimates(ax, t, ctl, style="-", tag=""):
    for col, lab, truth in EST:
        ax.plot(t["t"], t[col] / truth(ctl), style, lw=0.9, label=tag + lab)
    ax.axhline(1.0, color="k", lw=0.5)
    ax.set_ylabel("estimate / true")


def estimate_change(ax, t, ctl, style="-", tag=""):
    """How far adaptation moved each estimate: (estimate(t) - estimate(0)) / |true|."""
    for col, lab, truth in EST:
        ax.plot(t["t"], (t[col] - t[col][0]) / abs(truth(ctl)), style, lw=0.9, label=tag + lab)
    ax.set_ylabel("(est - est(0)) / |true|")


def run_plots(d):
    t = np.genfromtxt(d + "/trace.csv", delimiter=",", names=True)
    with open(d + "/scenario.json") as f:
        ctl = json.load(f)["controller"]
    on = t["control_on"] > 0.5
    t_on = t["t"][on][0] if on.any() else None
    plot_run(d, t, on, t_on, ctl)
    return t, ctl, t_on


def plot_run(d, t, on, t_on, ctl):
    def mark(ax):
        if t_on is not None and t_on > 0:
            ax.axvline(t_on, color="k", ls=":", lw=0.8)

    fig, ax = plt.subplots(3, 1, sharex=True, figsize=(8, 7))
    ax[0].plot(t["t"], t["h"] * 1e3); ax[0].set_ylabel("plunge h [mm]")
    ax[1].plot(t["t"], t["alpha"]); ax[1].set_ylabel("pitch alpha [rad]")
    ax[2].plot(t["t"], t["beta"], label="beta (flap)"); ax[2].plot(t["t"], t["u"], lw=0.6, label="u (servo command)")
    ax[2].set_ylabel("flap [rad]"); ax[2].set_xlabel("t [s]"); ax[2].legend(loc="upper right")
    for a in ax: a.grid(True); mark(a)
    fig.suptitle("Wing section: plunge, pitch and flap (cf. thesis fig. 3.2)")
    fig.tight_layout(); fig.savefig(d + "/wing_states.png", dpi=110); plt.close(fig)

    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(t["t"], t["alpha"]); ax.set_xlabel("t [s]"); ax.set_ylabel("alpha [rad]"); ax.grid(True); mark(ax)
    ax.set_title("Pitch time history (cf. thesis fig. 3.3)")
    fig.tight_layout(); fig.savefig(d + "/wing_pitch.png", dpi=110); plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 6))
    if t_on is not None and t_on > 0:
        ax.plot(t["alpha"][~on], t["alphad"][~on], lw=0.5, label="open loop")
    ax.plot(t["alpha"][on], t["alphad"][on], lw=0.7, label="control on")
    ax.set_xlabel("alpha [rad]"); ax.set_ylabel("alphadot [rad/s]"); ax.grid(True); ax.legend()
    ax.set_title("Pitch phase portrait (cf. thesis fig. 3.4)")
    fig.tight_layout(); fig.savefig(d + "/wing_phase.png", dpi=110); plt.close(fig)

    fig, ax = plt.subplots(4, 1, sharex=True, figsize=(8, 8))
    ax[0].plot(t["t"], t["e1"]); ax[0].set_ylabel("e1")
    ax[1].plot(t["t"], t["e2"]); ax[1].set_ylabel("e2")
    ax[2].semilogy(t["t"], np.maximum(t["V2"], 1e-12)); ax[2].set_ylabel("V2 (3.42)")
    ax[3].plot(t["t"], t["thb0_norm"], label="|theta0_bar|"); ax[3].plot(t["t"], t["thb1_norm"], label="|theta1_bar|")
    ax[3].set_ylabel("normalised estimates"); ax[3].legend(); ax[3].set_xlabel("t [s]")
    for a in ax: a.grid(True); mark(a)
    fig.tight_layout(); fig.savefig(d + "/wing_internals.png", dpi=110); plt.close(fig)

    fig, ax = plt.subplots(2, 1, sharex=True, figsize=(8, 7))
    estimates(ax[0], t, ctl)
    estimate_change(ax[1], t, ctl)
    for a in ax:
        mark(a); a.grid(True); a.legend(ncol=3, fontsize=8)
    ax[1].set_xlabel("t [s]")
    ax[0].set_title("Parameter estimates (update law %s)" % ctl.get("update_law", "thesis_gradient"))
    fig.tight_layout(); fig.savefig(d + "/wing_estimates.png", dpi=110); plt.close(fig)


d = sys.argv[1]
if os.path.exists(d + "/trace.csv"):
    run_plots(d)
else:
    runs = sorted(x for x in os.listdir(d) if os.path.exists(os.path.join(d, x, "trace.csv")))
    data = [(x,) + run_plots(os.path.join(d, x)) for x in runs]
    fig, ax = plt.subplots(5, 1, sharex=True, figsize=(9, 12))
    for name, t, ctl, t_on in data:
        ax[0].plot(t["t"], t["alpha"], lw=0.8, label=name)
        ax[1].plot(t["t"], t["beta"], lw=0.8, label=name)
        ax[2].plot(t["t"], t["thb0_norm"], lw=0.9, label=name + " |theta0_bar|")
        ax[2].plot(t["t"], t["thb1_norm"], "--", lw=0.9, label=name + " |theta1_bar|")
    styles = ["-", "--", ":", "-."]
    for i, (name, t, ctl, t_on) in enumerate(data):
        estimates(ax[3], t, ctl, styles[i % len(styles)], name + ": ")
        estimate_change(ax[4], t, ctl, styles[i % len(styles)], name + ": ")
    ax[0].set_ylabel("alpha [rad]"); ax[1].set_ylabel("flap beta [rad]"); ax[2].set_ylabel("normalised estimates")
    ax[4].set_xlabel("t [s]")
    for a in ax:
        a.grid(True); a.legend(fontsize=7, ncol=2)
    fig.suptitle("Side by side: " + ", ".join(x[0] for x in data))
    fig.tight_layout(); fig.savefig(d + "/wing_compare.png", dpi=110); plt.close(fig)
