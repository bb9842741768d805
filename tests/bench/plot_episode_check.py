#!/usr/bin/env python3
"""Checks scripts/plot_episode.py on synthetic episode folders (no simulation):
the title names the episode, never the temp folder; the threshold, every phase, the first
crossing and the sustained convergence are marked; summaries without the newer keys (and with
nulls) still plot. Reads the marks back from the PNG's text chunks (png_io.py).
Usage: plot_episode_check.py SCRIPTS_DIR WORK_DIR"""
import csv
import json
import os
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from png_io import text_chunks  # noqa: E402

try:
    import matplotlib  # noqa: F401  (what plot_episode.py needs)
except ImportError:
    print("SKIP: python3-matplotlib is not installed (scripts/install-deps.sh installs it)")
    sys.exit(77)

scripts, work = sys.argv[1], sys.argv[2]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def make(folder, est_col, summary, threshold=0.005):
    os.makedirs(folder)
    dt = 0.1
    rows, t = [], 0.0
    for phase, n in [("grasp", 5), ("desired", 10), ("desired_settle", 3), ("initial", 10), ("initial_settle", 3),
                     ("servo", 30)]:
        for k in range(n):
            t += dt
            r = {"time_s": f"{t:.3f}", "phase": phase, est_col: "", "shape_rmse_m": "", "tracking_rmse_m": "0.002"}
            if phase.startswith("initial"):
                r[est_col] = r["shape_rmse_m"] = "0.03"
            if phase == "servo":
                # 30 mm down to 1 mm; dips below 5 mm at k = 8, back above at k = 10, below from k = 14.
                v = 0.03 * (1 - k / 30) + 0.001
                if 8 <= k < 10:
                    v = 0.004
                elif 10 <= k < 14:
                    v = 0.006
                elif k >= 14:
                    v = 0.003
                r[est_col] = f"{v * 1.1:.6f}"
                r["shape_rmse_m"] = f"{v:.6f}"
            rows.append(r)
    with open(os.path.join(folder, "steps.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(folder, "summary.json"), "w") as f:
        json.dump(summary, f)
    with open(os.path.join(folder, "scenario.resolved.yaml"), "w") as f:
        f.write(f"name: X\nstop:\n  duration: 3\n  threshold: {threshold}\nservo:\n  gain: 0.5\n")


def plot(folder):
    r = subprocess.run([sys.executable, os.path.join(scripts, "plot_episode.py"), folder], capture_output=True, text=True)
    check(r.returncode == 0, f"plot_episode.py {os.path.basename(folder)} exits 0 ({r.stderr.strip()})")
    png = os.path.join(folder, "rmse.png")
    if not os.path.exists(png):
        return {}, {}
    meta = text_chunks(png)
    return meta, json.loads(meta.get("Description", "{}"))


# New summary keys, run in a suite cell's temp folder.
d = os.path.join(work, "T2.1.tmp-4242")
make(d, "estimate_rmse_m", {"scenario": "T2.1", "seed": 3, "status": "converged", "controller": "lattice",
                            "threshold_m": 0.005, "time_to_threshold_s": 0.9, "time_to_converged_s": 1.5})
meta, marks = plot(d)
check(meta.get("Title", "").startswith("T2.1 seed 3"), f"title names the episode: {meta.get('Title')!r}")
check("tmp" not in meta.get("Title", "tmp"), "title does not hold the temp folder name")
check(marks.get("threshold_mm") == 5.0, f"threshold line at 5 mm: {marks.get('threshold_mm')}")
check(marks.get("phases") == ["grasp", "desired", "desired_settle", "initial", "initial_settle", "servo"],
      f"every phase marked: {marks.get('phases')}")
check(abs((marks.get("first_crossing_s") or -1) - 0.9) < 1e-9, f"first crossing at 0.9 s: {marks.get('first_crossing_s')}")
check(abs((marks.get("converged_s") or -1) - 1.5) < 1e-9, f"sustained convergence at 1.5 s: {marks.get('converged_s')}")

# A suite row whose name differs from the scenario: both in the title.
d = os.path.join(work, "C1-exact.tmp-77")
make(d, "estimate_rmse_m", {"scenario": "C1", "seed": 1, "status": "stalled", "threshold_m": 0.005,
                            "time_to_threshold_s": None, "time_to_converged_s": None})
meta, marks = plot(d)
check(meta.get("Title", "").startswith("C1-exact: C1 seed 1"), f"row and scenario in the title: {meta.get('Title')!r}")
check(marks.get("first_crossing_s") is None and marks.get("converged_s") is None, "null times: nothing marked")

# An older folder: lattice_rmse_m column, no threshold_m / time_to_converged_s keys.
d = os.path.join(work, "old")
make(d, "lattice_rmse_m", {"scenario": "T2.2", "seed": 1, "status": "converged", "time_to_threshold_s": 0.8},
     threshold=0.004)
meta, marks = plot(d)
check(meta.get("Title", "").startswith("T2.2 seed 1"), f"old folder title: {meta.get('Title')!r}")
check(marks.get("threshold_mm") == 4.0, f"threshold from scenario.resolved.yaml: {marks.get('threshold_mm')}")
# Below 4 mm from servo frame 14 (t = 1.5 s of servo) to the end: both marks from the true RMSE;
# the summary's time_to_threshold_s (0.8 s: the estimate's crossing in older summaries) is not used.
check(marks.get("converged_s") is not None and abs(marks["converged_s"] - 1.5) < 1e-6,
      f"fallback: below the threshold from 1.5 s on: {marks.get('converged_s')}")
check(marks.get("first_crossing_s") is not None and abs(marks["first_crossing_s"] - 1.5) < 1e-6,
      f"fallback: true RMSE first below 4 mm at 1.5 s: {marks.get('first_crossing_s')}")
# Same folder at a 5 mm threshold: the dip at servo frames 8-9 is the first crossing (0.9 s).
make(os.path.join(work, "old5"), "lattice_rmse_m", {"scenario": "T2.2", "seed": 1, "status": "converged"})
meta, marks = plot(os.path.join(work, "old5"))
check(abs((marks.get("first_crossing_s") or -1) - 0.9) < 1e-6 and abs((marks.get("converged_s") or -1) - 1.5) < 1e-6,
      f"fallback at 5 mm: first 0.9 s, from here on 1.5 s: {marks.get('first_crossing_s')}, {marks.get('converged_s')}")

if failures:
    print(f"{len(failures)} check(s) failed", file=sys.stderr)
    sys.exit(1)
