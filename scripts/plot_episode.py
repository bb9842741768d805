#!/usr/bin/env python3
"""RMSE curves of one episode (like the paper's right-hand graphs) -> <dir>/rmse.png.

From <dir>/steps.csv (+ summary.json, scenario.resolved.yaml when present): the controller's own
error estimate (`estimate_rmse_m`, or `lattice_rmse_m` in older folders), the true shape RMSE and
the tracking RMSE vs time; every phase shaded and named, the threshold line labelled, and the
first crossing / sustained convergence of the true RMSE marked. The title names the episode
(scenario, seed, and the suite row / sweep cell when the folder is one), never a temp folder.
The PNG's text chunks hold `Title` and `Description` (JSON: the marks drawn) for tools and tests.
Usage: plot_episode.py RESULTS_DIR. Exits 2 (and the caller warns) if matplotlib is missing."""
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

PHASE_COLOURS = {"grasp": "#eeeeee", "desired": "#fde2e2", "desired_settle": "#fbeaea", "regrasp": "#eeeeee",
                 "initial": "#e2ecfd", "initial_settle": "#eaf0fb", "servo": "#e4f5e4"}


def num(x):
    try:
        v = float(x)
    except (TypeError, ValueError):
        return float("nan")
    return v if math.isfinite(v) else float("nan")


def column_mm(rows, key):
    return [num(r.get(key)) * 1e3 for r in rows]


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}


def threshold_from_yaml(path):
    """stop.threshold from scenario.resolved.yaml without a YAML library (block style only)."""
    try:
        with open(path) as f:
            text = f.read()
    except OSError:
        return None
    m = re.search(r"^stop:\s*\n((?:[ \t]+.*\n?)*)", text, re.M)
    if not m:
        return None
    t = re.search(r"^[ \t]+threshold:\s*([0-9.eE+-]+)", m.group(1), re.M)
    return num(t.group(1)) if t else None


def episode_title(d, summary):
    folder = os.path.basename(os.path.normpath(d))
    cell = re.sub(r"\.tmp-\d+$", "", folder)  # suite/sweep cells run in <id>.tmp-<pid>
    scen = summary.get("scenario") or cell
    title = f"{scen} seed {summary['seed']}" if "seed" in summary else scen
    if cell != folder or summary.get("task"):
        row = summary.get("task") or cell
        if row not in (scen, f"{scen}-s{summary.get('seed')}"):
            title = f"{row}: {title}"
    if summary.get("controller"):
        title += f" ({summary['controller']})"
    return title


def phase_spans(t, rows, t0):
    """[(phase, start, end)] in row order; a phase starts where the previous one ended."""
    spans = []
    prev_end = t0
    for ti, r in zip(t, rows):
        ph = r.get("phase", "")
        if spans and spans[-1][0] == ph:
            spans[-1][2] = ti
        else:
            spans.append([ph, prev_end, ti])
        prev_end = ti
    return spans


def main():
    d = sys.argv[1]
    with open(os.path.join(d, "steps.csv")) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        print("steps.csv is empty", file=sys.stderr)
        return 1
    summary = read_json(os.path.join(d, "summary.json"))
    t = [num(r["time_s"]) for r in rows]
    dt = t[1] - t[0] if len(t) > 1 else t[0]
    t0 = t[0] - dt
    est_key = "estimate_rmse_m" if "estimate_rmse_m" in rows[0] else "lattice_rmse_m"
    est = column_mm(rows, est_key)
    shape = column_mm(rows, "shape_rmse_m")
    track = column_mm(rows, "tracking_rmse_m")
    thr = summary.get("threshold_m")
    if not isinstance(thr, (int, float)):
        thr = threshold_from_yaml(os.path.join(d, "scenario.resolved.yaml"))
    thr_mm = thr * 1e3 if isinstance(thr, (int, float)) and math.isfinite(thr) else None

    fig, ax = plt.subplots(figsize=(8, 5.2))
    spans = phase_spans(t, rows, t0)
    for ph, a, b in spans:
        ax.axvspan(a, b, color=PHASE_COLOURS.get(ph, "#f4f4f4"), lw=0, zorder=0)
    est_label = ("controller's estimate (tracked lattice vs s*)" if est_key == "lattice_rmse_m"
                 else "controller's error estimate")
    ax.plot(t, est, color="tab:blue", lw=1.2, label=est_label, zorder=3)
    ax.plot(t, shape, color="tab:green", lw=1.8, label="true shape RMSE (simulator)", zorder=4)
    ax.plot(t, track, color="tab:orange", lw=0.9, alpha=0.8, label="tracking RMSE (tracked vs true points)", zorder=2)
    finite = [v for v in est + shape + track if math.isfinite(v) and v > 0]
    if thr_mm:
        finite.append(thr_mm)
    if finite and max(finite) / max(min(finite), 1e-6) > 30:
        ax.set_yscale("log")
    marks = {"title": None, "threshold_mm": thr_mm, "phases": [s[0] for s in spans],
             "first_crossing_s": None, "converged_s": None}
    if thr_mm:
        ax.axhline(thr_mm, color="black", ls="--", lw=1.0, label=f"threshold {thr_mm:.1f} mm", zorder=5)

    servo = [(ti, s) for ti, s, r in zip(t, shape, rows) if r.get("phase", "").startswith("servo")]
    t_servo0 = None
    for i, r in enumerate(rows):
        if r.get("phase") == "servo":
            t_servo0 = t[i - 1] if i > 0 else t0
            break

    def servo_time(key):
        """(present, absolute time or None) for a summary key in servo time."""
        if key not in summary:
            return False, None
        v = summary[key]
        if isinstance(v, (int, float)) and math.isfinite(v) and t_servo0 is not None:
            return True, t_servo0 + v
        return True, None

    # Summaries with time_to_converged_s time the TRUE RMSE (time_to_threshold_s: first crossing).
    # Older ones timed the controller's estimate, so both marks come from the true RMSE in
    # steps.csv: its first crossing, and the start of its final stretch below the threshold.
    have_conv, conv = servo_time("time_to_converged_s")
    if have_conv:
        _, first = servo_time("time_to_threshold_s")
    else:
        first = conv = None
        below = [thr_mm is not None and math.isfinite(v) and v < thr_mm for _, v in servo]
        if any(below):
            first = servo[below.index(True)][0]
        if below and below[-1]:
            k = len(below) - 1
            while k > 0 and below[k - 1]:
                k -= 1
            conv = servo[k][0]
    if first is not None:
        ax.axvline(first, color="tab:purple", ls=":", lw=1.4, zorder=6,
                   label=f"true RMSE first below threshold, servo t = {first - t_servo0:.2f} s")
        marks["first_crossing_s"] = first - t_servo0
    if conv is not None:
        ax.axvline(conv, color="tab:red", ls="-.", lw=1.4, zorder=6,
                   label=(f"converged (stayed below for stop.hold), servo t = {conv - t_servo0:.2f} s" if have_conv
                          else f"true RMSE below threshold from here on, servo t = {conv - t_servo0:.2f} s"))
        marks["converged_s"] = conv - t_servo0

    # Phase names above the plot, centred on their spans (short phases share a tick).
    ymax = ax.get_ylim()[1]
    xr = (t[-1] - t0) or 1.0
    last_x = -1e9
    for ph, a, b in spans:
        x = 0.5 * (a + b)
        if (x - last_x) / xr < 0.06:
            continue
        last_x = x
        ax.text(x, 1.01, ph.replace("_", " "), transform=ax.get_xaxis_transform(), ha="center", va="bottom",
                fontsize=7, color="#555555", rotation=0)
    title = episode_title(d, summary)
    status = summary.get("status")
    marks["title"] = title
    ax.set_title(title + (f"  -  {status}" if status else ""), pad=16, fontsize=11)
    ax.set(xlabel="simulated time [s] (background: phases)", ylabel="RMSE [mm]")
    ax.set_xlim(t0, t[-1])
    ax.grid(alpha=0.3, which="both")
    # Below the axes: inside, it hid the curves' start.
    ax.legend(fontsize=7.5, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, frameon=False)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "rmse.png"), dpi=100,
                metadata={"Title": title, "Description": json.dumps(marks)})
    return 0


if __name__ == "__main__":
    sys.exit(main())
