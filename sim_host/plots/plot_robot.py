#!/usr/bin/python3
"""Plots of a robot-vfc / robot-nf run (thesis figures 2.2-2.8).

usage: plot_robot.py DIR      (reads DIR/trace.csv and DIR/scenario.json, writes DIR/*.png)

robot-vfc: fig2_2_trajectory.png (end effector vs desired contour), fig2_3_tracking_errors.png
           (velocity-field tracking error eta1 and contour error), fig2_4_estimates.png,
           fig2_5_torques.png, lyapunov.png
robot-nf:  fig2_6_trajectory.png (obstacle map, path, goal), fig2_7_estimates.png,
           fig2_8_torques.png, lyapunov.png (V2 and phi)
If DIR/frozen/ holds the same run with the estimates frozen (robot-vfc-adapt, robot-nf-adapt,
or --compare_frozen=1), the estimate figure shows both and adaptation_on_vs_frozen.png compares
the task metric (VFC: contour error and |eta1|; NF: goal error and clearance); the frozen
run's own figures go to DIR/frozen/.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load(d):
    with open(os.path.join(d, "scenario.json")) as f:
        cfg = json.load(f)
    data = np.genfromtxt(os.path.join(d, "trace.csv"), delimiter=",", names=True)
    return cfg, data


def save(fig, d, name):
    fig.tight_layout()
    fig.savefig(os.path.join(d, name), dpi=110)
    plt.close(fig)


def estimates(cfg, tr, d, name, key, frozen=None):
    th0 = cfg[key]["theta0"]
    true = [cfg["plant"]["p1_true"], cfg["plant"]["p2_true"], cfg["plant"]["p3_true"],
            cfg["plant"]["fd1_true"], cfg["plant"]["fd2_true"]]
    labels = ["p1 [kg m²]", "p2 [kg m²]", "p3 [kg m²]", "fd1 [N m s]", "fd2 [N m s]"]
    fig, ax = plt.subplots(5, 1, figsize=(7, 9), sharex=True)
    for i in range(5):
        ax[i].plot(tr["t"], tr["th%d" % (i + 1)], label="estimate (adaptation on)")
        if frozen is not None:
            ax[i].plot(frozen["t"], frozen["th%d" % (i + 1)], color="C3", lw=0.8, label="frozen")
        ax[i].axhline(true[i], color="k", ls="--", lw=0.8, label="plant (true)")
        ax[i].axhline(th0[i], color="gray", ls=":", lw=0.8, label="initial")
        ax[i].set_ylabel(labels[i])
        ax[i].grid(True, alpha=0.3)
    ax[0].legend(fontsize=7, loc="best")
    ax[-1].set_xlabel("t [s]")
    fig.suptitle("Parameter estimates (%s)" % cfg["scenario"])
    save(fig, d, name)


def torques(cfg, tr, d, name):
    fig, ax = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    lim = cfg["plant"]["tau_max1_Nm"], cfg["plant"]["tau_max2_Nm"]
    for i in range(2):
        ax[i].plot(tr["t"], tr["tau%d" % (i + 1)], lw=0.6)
        ax[i].axhline(lim[i], color="r", ls=":", lw=0.8)
        ax[i].axhline(-lim[i], color="r", ls=":", lw=0.8)
        ax[i].set_ylabel("τ%d [N m] (link %d)" % (i + 1, i + 1))
        ax[i].grid(True, alpha=0.3)
    ax[-1].set_xlabel("t [s]")
    fig.suptitle("Control torques, applied (%s)" % cfg["scenario"])
    save(fig, d, name)


def load_frozen(d):
    f = os.path.join(d, "frozen")
    if not os.path.isfile(os.path.join(f, "trace.csv")):
        return None
    return load(f)[1]


def compare_vfc(cfg, tr, fr, d):
    w = cfg["metrics_window_s"]
    fig, ax = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for data, lab, c in ((tr, "adaptation on", "C0"), (fr, "frozen at θ̂(0)", "C3")):
        last = data["t"] >= data["t"][-1] - w
        rms = 1e3 * np.sqrt(np.mean(data["contour_err"][last] ** 2))
        ax[0].plot(data["t"], 1e3 * data["contour_err"], lw=0.5, color=c,
                   label="%s (rms last %.0f s %.2f mm)" % (lab, w, rms))
        ax[1].plot(data["t"], np.hypot(data["eta_true1"], data["eta_true2"]), lw=0.5, color=c, label=lab)
    ax[0].set_ylabel("‖x−xc‖−r0 [mm]")
    ax[0].set_ylim(-8, 8)
    ax[1].set_ylabel("‖η1‖ [rad/s]")
    ax[1].set_ylim(0, 0.3)
    for x in ax:
        x.grid(True, alpha=0.3)
        x.legend(fontsize=7, loc="upper right")
    ax[-1].set_xlabel("t [s]")
    fig.suptitle("VFC: adaptation on vs frozen (%s)" % cfg["scenario"])
    save(fig, d, "adaptation_on_vs_frozen.png")


def compare_nf(cfg, tr, fr, d):
    g1, g2 = cfg["nf"]["goal_m"]
    fig, ax = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for data, lab, c in ((tr, "adaptation on", "C0"), (fr, "frozen at θ̂(0)", "C3")):
        err = np.hypot(data["x1"] - g1, data["x2"] - g2)
        ax[0].semilogy(data["t"], np.maximum(err, 1e-7), lw=0.8, color=c, label=lab)
        ax[1].plot(data["t"], 1e3 * data["clearance"], lw=0.8, color=c, label=lab)
    ax[0].axhline(cfg["goal_tolerance_m"], color="k", ls=":", lw=0.8)
    ax[0].set_ylabel("‖x − x*‖ [m]")
    ax[1].set_ylabel("clearance [mm]")
    ax[0].set_xlim(0, min(5.0, tr["t"][-1]))
    for x in ax:
        x.grid(True, alpha=0.3)
        x.legend(fontsize=7, loc="upper right")
    ax[-1].set_xlabel("t [s]")
    fig.suptitle("NF: adaptation on vs frozen (%s)" % cfg["scenario"])
    save(fig, d, "adaptation_on_vs_frozen.png")


def vfc(cfg, tr, d, frozen=None):
    v = cfg["vfc"]
    fig, ax = plt.subplots(figsize=(6, 6))
    a = np.linspace(0, 2 * np.pi, 400)
    ax.plot(v["xc1_m"] + v["r0_m"] * np.cos(a), v["xc2_m"] + v["r0_m"] * np.sin(a), "k--", label="desired contour")
    ax.plot(tr["x1"], tr["x2"], lw=0.8, label="end effector")
    ax.plot(tr["x1"][0], tr["x2"][0], "go", label="start")
    ax.set_aspect("equal")
    ax.set_xlabel("x1 [m]")
    ax.set_ylabel("x2 [m]")
    ax.legend(loc="best", fontsize=8)
    ax.grid(True, alpha=0.3)
    ax.set_title("Fig 2.2: actual and desired trajectories")
    save(fig, d, "fig2_2_trajectory.png")

    fig, ax = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    ax[0].plot(tr["t"], tr["eta_true1"], lw=0.6)
    ax[0].set_ylabel("η1,1 [rad/s]")
    ax[1].plot(tr["t"], tr["eta_true2"], lw=0.6)
    ax[1].set_ylabel("η1,2 [rad/s]")
    ax[2].plot(tr["t"], 1e3 * tr["contour_err"], lw=0.6)
    ax[2].set_ylabel("‖x−xc‖−r0 [mm]")
    for x in ax:
        x.grid(True, alpha=0.3)
    ax[-1].set_xlabel("t [s]")
    fig.suptitle("Fig 2.3: velocity field tracking errors (true state)")
    save(fig, d, "fig2_3_tracking_errors.png")
    estimates(cfg, tr, d, "fig2_4_estimates.png", "vfc", frozen)
    if frozen is not None:
        compare_vfc(cfg, tr, frozen, d)
    torques(cfg, tr, d, "fig2_5_torques.png")

    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(tr["t"], tr["V"])
    ax.set_xlabel("t [s]")
    ax.set_ylabel("V1 (2.21)")
    ax.grid(True, alpha=0.3)
    save(fig, d, "lyapunov.png")


def nf(cfg, tr, d, frozen=None):
    n = cfg["nf"]
    fig, ax = plt.subplots(figsize=(6, 6))
    a = np.linspace(0, 2 * np.pi, 400)
    cx, cy = n["workspace_center_m"]
    r0 = n["workspace_radius_m"]
    ax.plot(cx + r0 * np.cos(a), cy + r0 * np.sin(a), "k-", label="workspace boundary")
    for i, (ox, oy, r) in enumerate(zip(n["obstacle_cx_m"], n["obstacle_cy_m"], n["obstacle_r_m"])):
        ax.fill(ox + r * np.cos(a), oy + r * np.sin(a), color="0.6", label="obstacles" if i == 0 else None)
        ax.text(ox, oy, str(i + 1), ha="center", va="center", fontsize=8)
    # φ level sets
    xs = np.linspace(cx - r0, cx + r0, 240)
    ys = np.linspace(cy - r0, cy + r0, 240)
    X, Y = np.meshgrid(xs, ys)
    g1, g2 = n["goal_m"]
    beta = r0 ** 2 - (X - cx) ** 2 - (Y - cy) ** 2
    inside = beta > 0
    for ox, oy, r in zip(n["obstacle_cx_m"], n["obstacle_cy_m"], n["obstacle_r_m"]):
        bi = (X - ox) ** 2 + (Y - oy) ** 2 - r ** 2
        inside &= bi > 0
        beta = beta * bi
    gd = (X - g1) ** 2 + (Y - g2) ** 2
    k = n["kappa"]
    with np.errstate(all="ignore"):
        phi = gd / (gd ** k + np.where(inside, beta, np.nan)) ** (1.0 / k)
    ax.contour(X, Y, phi, levels=np.linspace(0.1, 0.9, 9), linewidths=0.4, cmap="viridis")
    ax.plot(tr["x1"], tr["x2"], "b", lw=1.0, label="end effector")
    ax.plot(tr["x1"][0], tr["x2"][0], "go", label="start")
    ax.plot(g1, g2, "r*", ms=12, label="goal x*")
    ax.set_aspect("equal")
    ax.set_xlabel("x1 [m]")
    ax.set_ylabel("x2 [m]")
    ax.legend(loc="lower left", fontsize=7)
    ax.set_title("Fig 2.6: NF trajectory (φ level sets 0.1..0.9)")
    save(fig, d, "fig2_6_trajectory.png")
    estimates(cfg, tr, d, "fig2_7_estimates.png", "nf", frozen)
    if frozen is not None:
        compare_nf(cfg, tr, frozen, d)
    torques(cfg, tr, d, "fig2_8_torques.png")

    fig, ax = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    ax[0].plot(tr["t"], tr["V"], label="V2 (2.36)")
    ax[0].plot(tr["t"], tr["phi"], label="φ(x)")
    ax[0].legend()
    ax[0].set_ylabel("V2, φ")
    err = np.hypot(tr["x1"] - g1, tr["x2"] - g2)
    ax[1].semilogy(tr["t"], np.maximum(err, 1e-7))
    ax[1].set_ylabel("‖x − x*‖ [m]")
    ax[2].plot(tr["t"], 1e3 * tr["clearance"])
    ax[2].set_ylabel("clearance [mm]")
    ax[-1].set_xlabel("t [s]")
    for x in ax:
        x.grid(True, alpha=0.3)
    save(fig, d, "lyapunov.png")


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    d = sys.argv[1]
    cfg, tr = load(d)
    frozen = load_frozen(d)
    draw = vfc if cfg["mode"] == "velocity_field" else nf
    draw(cfg, tr, d, frozen)
    if frozen is not None:
        fd = os.path.join(d, "frozen")
        draw(load(fd)[0], frozen, fd)
    return 0


if __name__ == "__main__":
    sys.exit(main())
