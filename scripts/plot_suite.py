#!/usr/bin/env python3
"""FPS bar chart of a suite (tracking, servoing, both per task) from <dir>/summary.csv ->
<dir>/fps.png, and final-vs-initial true RMSE per task -> <dir>/rmse.png.
Usage: plot_suite.py RESULTS_DIR. Exits 2 (and the caller warns) if matplotlib is missing."""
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


def num(r, k, scale=1.0):
    v = r.get(k, "")
    return float(v) * scale if v not in ("", None) else 0.0


def main():
    d = sys.argv[1]
    with open(os.path.join(d, "summary.csv")) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return 1
    names = [f'{r["task"]}' + ("" if len({x["seed"] for x in rows}) == 1 else f' s{r["seed"]}') for r in rows]
    x = range(len(rows))
    w = 0.27
    fig, ax = plt.subplots(figsize=(max(6, 0.5 * len(rows)), 4))
    ax.bar([i - w for i in x], [num(r, "fps_tracking") for r in rows], w, label="tracking")
    ax.bar(list(x), [num(r, "fps_servoing") for r in rows], w, label="servoing")
    ax.bar([i + w for i in x], [num(r, "fps_total") for r in rows], w, label="tracking + servoing")
    ax.set_yscale("log")
    ax.set_xticks(list(x))
    ax.set_xticklabels(names, rotation=60, ha="right", fontsize=8)
    ax.set(ylabel="frames per second", title="FPS per task (one core, sim and render excluded)")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "fps.png"), dpi=110)

    fig, ax = plt.subplots(figsize=(max(6, 0.5 * len(rows)), 4))
    ax.bar([i - 0.2 for i in x], [num(r, "shape_rmse_initial_m", 1e3) for r in rows], 0.4, label="initial")
    ax.bar([i + 0.2 for i in x], [num(r, "shape_rmse_final_m", 1e3) for r in rows], 0.4, label="final")
    ax.axhline(5, color="grey", ls="--", lw=0.8)
    ax.set_xticks(list(x))
    ax.set_xticklabels(names, rotation=60, ha="right", fontsize=8)
    ax.set(ylabel="true shape RMSE [mm]", title="initial vs final true shape RMSE")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "rmse.png"), dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
