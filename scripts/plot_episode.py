#!/usr/bin/env python3
"""RMSE curves of one episode (like the paper's right-hand graphs): the controller's own
error estimate, true shape RMSE and tracking RMSE vs time, from <dir>/steps.csv -> <dir>/rmse.png.
Usage: plot_episode.py RESULTS_DIR. Exits 2 (and the caller warns) if matplotlib is missing."""
import csv
import os
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib not available (apt-get install python3-matplotlib)", file=sys.stderr)
    sys.exit(2)


def column(rows, key):
    return [float(r[key]) * 1e3 if r.get(key) not in (None, "") else float("nan") for r in rows]


def main():
    d = sys.argv[1]
    with open(os.path.join(d, "steps.csv")) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        print("steps.csv is empty", file=sys.stderr)
        return 1
    t = [float(r["time_s"]) for r in rows]
    fig, ax = plt.subplots(figsize=(7, 4))
    est = "estimate_rmse_m" if "estimate_rmse_m" in rows[0] else "lattice_rmse_m"
    ax.plot(t, column(rows, est), label="controller's estimate (arap: lattice RMSE)")
    ax.plot(t, column(rows, "shape_rmse_m"), label="true shape RMSE (simulator)")
    ax.plot(t, column(rows, "tracking_rmse_m"), label="tracking RMSE", alpha=0.7)
    servo = [ti for ti, r in zip(t, rows) if r["phase"].startswith("servo")]
    if servo:
        ax.axvline(servo[0], color="grey", ls="--", lw=0.8)
        ax.text(servo[0], ax.get_ylim()[1] * 0.95, " servo", color="grey", va="top")
    title = os.path.basename(os.path.normpath(d))
    ax.set(xlabel="time [s]", ylabel="RMSE [mm]", title=title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "rmse.png"), dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
