#!/usr/bin/env python3
"""Plots of the UUV scenarios (thesis fig. 4.1 and more).

usage: plot_uuv.py DIR
       plot_uuv.py --table DIR [DIR ...]
  DIR/trace.csv (uuv-track, uuv-practical*) -> metrics.csv (steady-state figures, see
  metrics()), ep.png (fig. 4.1: ep(t) components and |ep|),
  path3d.png (3-D path against pd), inputs.png (u1, torques, saturation), rates.png (w, V),
  torque_rates.png (torques and body rates on linear axes, with the actuator limit of
  DIR/scenario.json and rms / peak over t >= settle in the titles).
  DIR/sweep.csv (uuv-sweep) -> sweep.png (steady |ep| vs mu against the predicted radius).
  --table: one markdown row per DIR from DIR/metrics.csv (written from DIR/trace.csv first
  if it is missing), the table of docs/uuv.md "Thesis gains against the practical
  configuration".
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
                    f"peak |u2,i| (whole run) {np.max(np.abs(u2)):.4g} N m, on limit (whole run) "
                    f"{np.sum(d['sat_u2']) * (t[1] - t[0]):.2f} s",
                    fontsize=9)
    for i, c in enumerate(("wx", "wy", "wz")):
        ax[1].plot(t, d[c], lw=0.5, label=c)
    ax[1].set_ylabel("w [rad/s]")
    ax[1].legend(loc="upper right")
    ax[1].set_title(f"body rate rms |w| (t >= {settle:.0f} s) {np.sqrt(np.mean(wn[k] ** 2)):.3g} rad/s, "
                    f"peak (whole run) {np.max(wn):.3g} rad/s", fontsize=9)
    ax[2].plot(t, d["u1"], lw=0.6)
    ax[2].set_ylabel("u1 [N]")
    ax[2].set_xlabel("t [s]")
    ax[2].set_title(f"thrust rms (t >= {settle:.0f} s) {np.sqrt(np.mean(d['u1'][k] ** 2)):.3g} N", fontsize=9)
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "torque_rates.png"), dpi=110)
    plt.close(fig)


def scenario(out):
    import json

    sj = os.path.join(out, "scenario.json")
    if not os.path.exists(sj):
        return {}
    with open(sj) as f:
        return json.load(f)


def pd_dot(t):
    """d/dt of pd(t) = sin(0.1 t) (1 - exp(-0.01 t^2)) [1 1 1] (4.47), per axis."""
    e = np.exp(-0.01 * t * t)
    return 0.1 * np.cos(0.1 * t) * (1.0 - e) + np.sin(0.1 * t) * 0.02 * t * e


def rot_t_times(q0, qv, x):
    """R(q)' x per row, R' = (q0^2 - qv'qv) I + 2 qv qv' - 2 q0 S(qv) (4.2)."""
    n = np.sqrt(q0 * q0 + np.sum(qv * qv, axis=1))
    q0 = q0 / n
    qv = qv / n[:, None]
    return ((q0 * q0 - np.sum(qv * qv, axis=1))[:, None] * x + 2.0 * qv * np.sum(qv * x, axis=1)[:, None]
            - 2.0 * q0[:, None] * np.cross(qv, x))


METRIC_COLUMNS = [
    "scenario", "scalar", "rate_hz", "settle_s", "steady_s",
    "ss_max_ep_m", "ss_rms_ep_m", "pred_ep_m", "pred_ep_delta_m",
    "ss_rms_u2_Nm", "ss_rms_du2_Nm", "ss_peak_u2_Nm", "peak_u2_Nm", "ss_sat_u2_s", "sat_u2_s", "sat_u1_s",
    "ss_rms_w_radps", "ss_peak_w_radps", "peak_w_radps", "ss_rms_u1_N", "ss_peak_u1_N",
    "ss_sign_changes_hz", "ss_sign_changes_sum_hz", "ss_reversals_hz", "ss_reversals_sum_hz",
]


def metrics(d, out):
    """Steady-state figures of one run -> DIR/metrics.csv (one header row, one value row).

    Steady window: t >= metrics.settle_s of DIR/scenario.json (else the last 60 s). Columns:
    ss_max_ep_m / ss_rms_ep_m   max and rms |ep| (the trace's true error);
    pred_ep_m, pred_ep_delta_m  max over the window of |(M - I) R' pd'| / mu and
                                |(M - I) R' pd' + delta| / mu (the ball of the error argument);
    ss_rms_u2_Nm                rms of |u2| (Euclidean norm of the applied torques);
    ss_rms_du2_Nm               rms of |u2(k) - u2(k-1)| (the period-to-period torque step:
                                chatter, where the rms above is dominated by the manoeuvres);
    ss_peak_u2_Nm, peak_u2_Nm   max |u2,i| over the window / over the run;
    ss_sat_u2_s, sat_u2_s       time with the torque command on its limit (controller flag
                                sat_u2), window / run; sat_u1_s the thrust, run;
    ss_rms_w_radps, *_peak_w_*  rms and max |w| (window), max |w| (run);
    ss_rms_u1_N, ss_peak_u1_N   rms and max |u1| (window);
    ss_sign_changes_hz          torque sign changes per second, max over the three axes (the
                                summary.json metric: a change is + to - or - to +, a period
                                with u2,i = 0 neither ends nor starts a sign);
    ss_sign_changes_sum_hz      the same summed over the three axes;
    ss_reversals_hz (_sum_)     reversals between u2,i <= -1 N m and >= +1 N m (values in
                                between ignored), max over the axes (summed).
    """
    t = d["t"]
    sc = scenario(out)
    dt = 1.0 / sc["rate_hz"] if "rate_hz" in sc else float(t[1] - t[0])
    settle = sc.get("metrics", {}).get("settle_s", t[-1] + dt - 60.0)
    k = t >= settle
    steady_s = np.count_nonzero(k) * dt
    u2 = np.stack([d["tx"], d["ty"], d["tz"]], axis=1)
    w = np.stack([d["wx"], d["wy"], d["wz"]], axis=1)
    un = np.linalg.norm(u2, axis=1)
    wn = np.linalg.norm(w, axis=1)
    row = {"scenario": sc.get("scenario", os.path.basename(os.path.normpath(out))),
           "scalar": sc.get("scalar", ""), "rate_hz": 1.0 / dt, "settle_s": settle, "steady_s": steady_s}
    row["ss_max_ep_m"] = np.max(d["ep_norm"][k])
    row["ss_rms_ep_m"] = np.sqrt(np.mean(d["ep_norm"][k] ** 2))
    ctl = sc.get("controller", {})
    m = np.array(sc.get("plant", {}).get("m", [215.0, 265.0, 265.0]))
    if "mu" in ctl:
        qv = np.stack([d["q1"], d["q2"], d["q3"]], axis=1)
        pd1 = np.repeat(pd_dot(t)[:, None], 3, axis=1)
        bias = (m - 1.0) * rot_t_times(d["q0"], qv, pd1)
        row["pred_ep_m"] = np.max(np.linalg.norm(bias[k], axis=1)) / ctl["mu"]
        bias[:, 0] += ctl["delta1"]
        row["pred_ep_delta_m"] = np.max(np.linalg.norm(bias[k], axis=1)) / ctl["mu"]
    else:
        row["pred_ep_m"] = row["pred_ep_delta_m"] = float("nan")
    row["ss_rms_u2_Nm"] = np.sqrt(np.mean(un[k] ** 2))
    du = np.linalg.norm(np.diff(u2, axis=0), axis=1)
    row["ss_rms_du2_Nm"] = np.sqrt(np.mean(du[k[1:]] ** 2))
    row["ss_peak_u2_Nm"] = np.max(np.abs(u2[k]))
    row["peak_u2_Nm"] = np.max(np.abs(u2))
    row["ss_sat_u2_s"] = np.count_nonzero(d["sat_u2"][k] > 0.5) * dt
    row["sat_u2_s"] = np.count_nonzero(d["sat_u2"] > 0.5) * dt
    row["sat_u1_s"] = np.count_nonzero(d["sat_u1"] > 0.5) * dt
    row["ss_rms_w_radps"] = np.sqrt(np.mean(wn[k] ** 2))
    row["ss_peak_w_radps"] = np.max(wn[k])
    row["peak_w_radps"] = np.max(wn)
    row["ss_rms_u1_N"] = np.sqrt(np.mean(d["u1"][k] ** 2))
    row["ss_peak_u1_N"] = np.max(np.abs(d["u1"][k]))
    changes, revs = [], []
    for i in range(3):
        u = u2[:, i]
        s = np.sign(u)
        # The sign in force before each period: the last nonzero sign (0 before the first).
        last = np.where(s != 0.0, s, np.nan)
        idx = np.where(~np.isnan(last), np.arange(len(u)), 0)
        np.maximum.accumulate(idx, out=idx)
        held = np.where(np.isnan(last[idx]), 0.0, last[idx])
        prev = np.concatenate(([0.0], held[:-1]))
        changes.append(np.count_nonzero(k & (s * prev < 0.0)))
        side = np.where(u >= 1.0, 1.0, np.where(u <= -1.0, -1.0, 0.0))
        side_k = side[k]
        nz = side_k[side_k != 0.0]
        revs.append(np.count_nonzero(nz[1:] != nz[:-1]))
    row["ss_sign_changes_hz"] = max(changes) / steady_s
    row["ss_sign_changes_sum_hz"] = sum(changes) / steady_s
    row["ss_reversals_hz"] = max(revs) / steady_s
    row["ss_reversals_sum_hz"] = sum(revs) / steady_s
    with open(os.path.join(out, "metrics.csv"), "w") as f:
        f.write(",".join(METRIC_COLUMNS) + "\n")
        f.write(",".join(v if isinstance(v, str) else "%.9g" % v for v in (row[c] for c in METRIC_COLUMNS)) + "\n")
    return row


def load_metrics(out):
    path = os.path.join(out, "metrics.csv")
    if not os.path.exists(path):
        return metrics(load(os.path.join(out, "trace.csv")), out)
    with open(path) as f:
        cols = f.readline().strip().split(",")
        vals = f.readline().strip().split(",")
    row = {}
    for c, v in zip(cols, vals):
        try:
            row[c] = float(v)
        except ValueError:
            row[c] = v
    return row


def fmt(x, unit):
    """3 significant digits, k-prefixed from 10^4 on: 23.8 kN·m, 81.5 N·m, 0.026 N·m."""
    if abs(x) >= 1e4:
        return f"{x / 1e3:.3g} k{unit}"
    return f"{x:.3g} {unit}"


def table(dirs):
    """Markdown table of metrics.csv rows (docs/uuv.md), one per DIR, labelled by DIR's name."""
    print("| run | scalar | steady max ‖ep‖ (pred.) | rms ‖u2‖ | peak \\|u2,i\\| | on torque limit (whole run) "
          "| rms ‖ω‖ | peak ‖ω‖ (whole run) | rms u1 | torque sign changes/s (max axis; sum) "
          "| reversals ±1 N·m /s (max axis) | rms ‖Δu2‖ per period |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for out in dirs:
        r = load_metrics(out)
        print(f"| {os.path.basename(os.path.normpath(out))} | {r['scalar']} "
              f"| {r['ss_max_ep_m'] * 1e3:.1f} mm ({r['pred_ep_delta_m'] * 1e3:.1f}) "
              f"| {fmt(r['ss_rms_u2_Nm'], 'N·m')} | {fmt(r['ss_peak_u2_Nm'], 'N·m')} "
              f"| {r['ss_sat_u2_s']:.2f} s ({r['sat_u2_s']:.2f} s) | {r['ss_rms_w_radps']:.3g} rad/s "
              f"| {r['ss_peak_w_radps']:.3g} ({r['peak_w_radps']:.3g}) rad/s | {r['ss_rms_u1_N']:.3g} N "
              f"| {r['ss_sign_changes_hz']:.1f}; {r['ss_sign_changes_sum_hz']:.1f} | {r['ss_reversals_hz']:.1f} "
              f"| {fmt(r['ss_rms_du2_Nm'], 'N·m')} |")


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
    if sys.argv[1] == "--table":
        table(sys.argv[2:])
        return
    out = sys.argv[1]
    if os.path.exists(os.path.join(out, "trace.csv")):
        d = load(os.path.join(out, "trace.csv"))
        metrics(d, out)
        track(d, out)
        torque_rates(d, out)
    if os.path.exists(os.path.join(out, "sweep.csv")):
        sweep(load(os.path.join(out, "sweep.csv")), out)


if __name__ == "__main__":
    main()
