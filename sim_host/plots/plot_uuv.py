#!/usr/bin/env python3
"""Plots of the UUV scenarios (thesis fig. 4.1 and more).

usage: plot_uuv.py DIR
  DIR/trace.csv (uuv-track, uuv-practical*) -> ep.png (fig. 4.1: ep(t) components and |ep|),
  path3d.png (3-D path against pd), inputs.png (u1, torques, saturation), rates.png (w, V),
  torque_rates.png (torques and body rates on linear axes, with the actuator limit of
  DIR/scenario.json and rms / peak over t >= settle in the titles).
  DIR/sweep.csv (uuv-sweep) -> sweep.png (steady |ep| vs mu against the predicted radius).
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load(path):
    with open(path) as f:
        cols = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {c: data[:, i] for i, c in enumerate(cols)}


def track(d, out):
    t = d["t"]
    fig, ax = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    for i, c in enumerate("xyz"):
        ax[i].plot(t, d["ep" + c] * 1e3, lw=0.8)
        ax[i].set_ylabel(f"ep{i + 1} [mm]")
        ax[i].grid(True, alpha=0.3)
    ax[3].plot(t, d["ep_norm"] * 1e3, lw=0.8, color="k")
    ax[3].set_ylabel("|ep| [mm]")
    ax[3].set_xlabel("t [s]")
    ax[3].grid(True, alpha=0.3)
    fig.suptitle("Position tracking error ep(t) (thesis fig. 4.1)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "ep.png"), dpi=110)
    plt.close(fig)

    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(111, projection="3d")
    ax.plot(d["pdx"], d["pdy"], d["pdz"], "k--", lw=1.0, label="pd")
    ax.plot(d["px"], d["py"], d["pz"], lw=0.8, label="p")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend()
    ax.set_title("3-D path p(t) against pd(t)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "path3d.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    ax[0].plot(t, d["u1"], lw=0.6)
    ax[0].set_ylabel("u1 [N]")
    for c in ("tx", "ty", "tz"):
        ax[1].plot(t, d[c], lw=0.5, label=c)
    ax[1].set_ylabel("u2 [N m]")
    ax[1].set_yscale("symlog", linthresh=10.0)
    ax[1].legend(loc="upper right")
    ax[2].plot(t, d["sat_u1"], lw=0.8, label="u1 saturated")
    ax[2].plot(t, d["sat_u2"] * 0.9, lw=0.8, label="u2 saturated")
    ax[2].plot(t, d["safe"] * 0.8, lw=0.8, label="safe state")
    ax[2].set_ylabel("flags")
    ax[2].legend(loc="upper right")
    ax[2].set_xlabel("t [s]")
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "inputs.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for c in ("wx", "wy", "wz"):
        ax[0].plot(t, d[c], lw=0.6, label=c)
    ax[0].set_ylabel("w [rad/s]")
    ax[0].legend(loc="upper right")
    for c in ("vx", "vy", "vz"):
        ax[1].plot(t, d[c], lw=0.6, label=c)
    ax[1].set_ylabel("v [m/s]")
    ax[1].legend(loc="upper right")
    ax[2].semilogy(t, np.maximum(d["V"], 1e-12), lw=0.6)
    ax[2].set_ylabel("V (4.34)")
    ax[2].set_xlabel("t [s]")
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "rates.png"), dpi=110)
    plt.close(fig)


def torque_rates(d, out):
    import json

    t = d["t"]
    lim = None
    settle = 60.0
    name = ""
    sj = os.path.join(out, "scenario.json")
    if os.path.exists(sj):
        with open(sj) as f:
            sc = json.load(f)
        lim = max(sc["plant"]["u2_max_Nm"])
        settle = sc["metrics"]["settle_s"]
        name = sc.get("scenario", "")
    k = t >= settle
    u2 = np.stack([d["tx"], d["ty"], d["tz"]], axis=1)
    w = np.stack([d["wx"], d["wy"], d["wz"]], axis=1)
    un = np.linalg.norm(u2, axis=1)
    wn = np.linalg.norm(w, axis=1)
    fig, ax = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    for i, c in enumerate(("tx", "ty", "tz")):
        ax[0].plot(t, d[c], lw=0.5, label=c)
    if lim is not None and lim < 1e4:
        for s in (-1, 1):
            ax[0].axhline(s * lim, color="r", ls="--", lw=0.8)
    ax[0].set_ylabel("u2 [N m]")
    ax[0].legend(loc="upper right")
    ax[0].set_title(f"{name}: torque rms |u2| (t >= {settle:.0f} s) {np.sqrt(np.mean(un[k] ** 2)):.4g} N m, "
                    f"peak |u2,i| {np.max(np.abs(u2)):.4g} N m, on limit {np.sum(d['sat_u2']) * (t[1] - t[0]):.2f} s",
                    fontsize=9)
    for i, c in enumerate(("wx", "wy", "wz")):
        ax[1].plot(t, d[c], lw=0.5, label=c)
    ax[1].set_ylabel("w [rad/s]")
    ax[1].legend(loc="upper right")
    ax[1].set_title(f"body rate rms |w| (t >= {settle:.0f} s) {np.sqrt(np.mean(wn[k] ** 2)):.3g} rad/s, "
                    f"peak {np.max(wn):.3g} rad/s", fontsize=9)
    ax[2].plot(t, d["u1"], lw=0.6)
    ax[2].set_ylabel("u1 [N]")
    ax[2].set_xlabel("t [s]")
    ax[2].set_title(f"thrust rms (t >= {settle:.0f} s) {np.sqrt(np.mean(d['u1'][k] ** 2)):.3g} N", fontsize=9)
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "torque_rates.png"), dpi=110)
    plt.close(fig)


def sweep(d, out):
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].loglog(d["mu"], d["ss_max_ep_m"] * 1e3, "o-", label="measured max |ep| (t >= settle)")
    ax[0].loglog(d["mu"], d["predicted_ep_m"] * 1e3, "s--", label="max |(M - I) R' pd'| / mu")
    ax[0].set_xlabel("mu")
    ax[0].set_ylabel("ball radius [mm]")
    ax[0].legend()
    ax[0].grid(True, which="both", alpha=0.3)
    ax[1].semilogx(d["mu"], d["ss_max_u1_N"], "o-", label="max |u1| [N]")
    ax[1].semilogx(d["mu"], d["ss_rms_u2_Nm"], "s-", label="rms |u2| [N m]")
    ax[1].set_xlabel("mu")
    ax[1].set_yscale("log")
    ax[1].legend()
    ax[1].grid(True, which="both", alpha=0.3)
    fig.suptitle("Gain sweep: Theorem 4 ball radius and its cost")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "sweep.png"), dpi=110)
    plt.close(fig)


def main():
    out = sys.argv[1]
    if os.path.exists(os.path.join(out, "trace.csv")):
        d = load(os.path.join(out, "trace.csv"))
        track(d, out)
        torque_rates(d, out)
    if os.path.exists(os.path.join(out, "sweep.csv")):
        sweep(load(os.path.join(out, "sweep.csv")), out)


if __name__ == "__main__":
    main()
