#!/usr/bin/env python3
"""S2's singular passage: how each Jacobian variant sees the path from curved down to curved up.

Reads episode folders run with the arap controller's Jacobian probes
(`--set "servo.probe_jacobians=[...]"`, controller/arap/include/softbench/arap/jacobian_probe.h), i.e. steps.csv
columns sigma_min_<v> and descent_<v> beside jacobian_sigma_min (the variant that drives), plus
scenario.resolved.yaml (servo.jacobian, sim.gravity) and summary.json. The path coordinate is
the left gripper's rotation about the world y axis from its rest pose, 2·atan2(q_y, q_w) from
the g0_q* columns (S2's grippers rotate about y only): +0.6 rad at the initial shape (curved
down), −0.6 rad at the desired one (curved up), 0 where the edges are level (the flat passage).
Draws, over the servo phase:
  (a) σ_min of the action-masked J_sp of every variant against that angle, one line style per
      gravity (solid g = 9.81, dashed g = 0);
  (b) the angle against time (who passes the flat passage);
  (c) the true shape RMSE against time;
  (d) descent_<v>: cos(J_v ξ, −e) of the twist ξ actually sent, per variant (1 = the command
      moves the shape straight at the target according to v, < 0 = away from it).
Writes OUT.png and OUT.csv (the plotted series, one row per run, variant and servo step).
Usage: plot_singular.py OUT.png RUN_DIR... Exits 2 if matplotlib is missing."""
import csv
import json
import math
import os
import re
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib not available (apt-get install python3-matplotlib)", file=sys.stderr)
    sys.exit(2)

COLOURS = {"exact": "#1f77b4", "paper": "#d62728", "numeric": "#2ca02c", "paper-centred": "#9467bd"}


def num(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return float("nan")


def resolved(path, section, key):
    """`key` under the top-level `section` of a resolved scenario (plain block YAML)."""
    cur = None
    for line in open(path):
        if re.match(r"^\S", line):
            cur = line.split(":")[0].strip()
        elif cur == section:
            m = re.match(r"^  (\w+):\s*(.*)$", line)
            if m and m.group(1) == key:
                return m.group(2).strip()
    return None


def load(run):
    rows = [r for r in csv.DictReader(open(os.path.join(run, "steps.csv"))) if r["phase"] in ("servo", "servo_hold")]
    scen = os.path.join(run, "scenario.resolved.yaml")
    drive = resolved(scen, "servo", "jacobian")
    g = num(resolved(scen, "sim", "gravity"))
    status = json.load(open(os.path.join(run, "summary.json"))).get("status", "?")
    t0 = num(rows[0]["time_s"]) if rows else 0.0
    t = [num(r["time_s"]) - t0 for r in rows]
    variants = {drive: [num(r.get("jacobian_sigma_min")) for r in rows]}
    descent = {}
    for c in rows[0].keys() if rows else []:
        if c.startswith("sigma_min_"):
            variants[c[len("sigma_min_"):]] = [num(r[c]) for r in rows]
        if c.startswith("descent_"):
            descent[c[len("descent_"):]] = [num(r[c]) for r in rows]
    return {"dir": run, "drive": drive, "g": g, "status": status, "t": t,
            "angle": [2.0 * math.atan2(num(r["g0_qy"]), num(r["g0_qw"])) for r in rows],
            "rmse": [num(r["shape_rmse_m"]) for r in rows], "sigma": variants, "descent": descent}


def main():
    if len(sys.argv) < 3:
        print(__doc__, file=sys.stderr)
        sys.exit(1)
    out, runs = sys.argv[1], [load(d) for d in sys.argv[2:]]
    fig, ax = plt.subplots(2, 2, figsize=(12, 8.5))
    style = lambda r: "-" if r["g"] > 0 else "--"
    label = lambda r: f"driven by {r['drive']}, g = {r['g']:g} ({r['status']})"
    for r in runs:
        for v, s in r["sigma"].items():
            ax[0, 0].plot(r["angle"], s, style(r), color=COLOURS.get(v, "k"), lw=1.2,
                          alpha=1.0 if r["drive"] == "exact" else 0.45,
                          label=f"σ_min {v} · {label(r)}")
        c = COLOURS.get(r["drive"], "k")
        ax[0, 1].plot(r["t"], r["angle"], style(r), color=c, label=label(r))
        ax[1, 0].plot(r["t"], [e * 1e3 for e in r["rmse"]], style(r), color=c, label=label(r))
        for v, d in r["descent"].items():
            ax[1, 1].plot(r["t"], d, style(r), color=COLOURS.get(v, "k"), lw=1.0,
                          label=f"descent by {v} · {label(r)}")
    ax[0, 0].axvline(0, color="grey", lw=0.8)
    ax[0, 0].invert_xaxis()
    ax[0, 0].set_yscale("log")
    ax[1, 1].set_ylim(-1.05, 1.05)
    ax[1, 0].axhline(5, color="grey", lw=0.8, ls=":")
    for a in (ax[0, 1], ax[1, 1]):
        a.axhline(0, color="grey", lw=0.8)
    axes = {(0, 0): ("left gripper rotation about y [rad] (+0.6 initial, 0 edges level, −0.6 desired)",
                     "σ_min of masked J_sp [m/m, m/rad]", "(a) conditioning along the path"),
            (0, 1): ("servo time [s]", "left gripper rotation about y [rad]", "(b) does the sheet pass the flat passage?"),
            (1, 0): ("servo time [s]", "true shape RMSE [mm]", "(c) true error (5 mm threshold dotted)"),
            (1, 1): ("servo time [s]", "cos(J_v ξ, −e) [-]", "(d) the command sent, judged by each variant")}
    for (i, j), (xl, yl, title) in axes.items():
        ax[i, j].set_xlabel(xl)
        ax[i, j].set_ylabel(yl)
        ax[i, j].set_title(title)
    for a in ax.flat:
        a.legend(fontsize=6.5, loc="best")
        a.grid(alpha=0.3)
    fig.suptitle("S2 (thick paper, curved down → curved up, no plan): Jacobian conditioning and descent")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    with open(os.path.splitext(out)[0] + ".csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["run", "driven_by", "gravity", "variant", "servo_time_s", "gripper_angle_rad", "shape_rmse_m", "sigma_min",
                    "descent"])
        for r in runs:
            for v, s in r["sigma"].items():
                d = r["descent"].get(v, [float("nan")] * len(s))
                for k in range(len(s)):
                    w.writerow([os.path.basename(os.path.normpath(r["dir"])), r["drive"], r["g"], v, f"{r['t'][k]:.4f}",
                                f"{r['angle'][k]:.6g}", f"{r['rmse'][k]:.6g}", f"{s[k]:.6g}", f"{d[k]:.6g}"])
    print(out)


if __name__ == "__main__":
    main()
