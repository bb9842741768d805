#!/usr/bin/env python3
"""Plots of `softbench jacobians` (matplotlib, Agg).

usage: plot_jacobians.py DIR
  DIR/jacobians.csv -> jacobians_summary.png (median error / cosine / cost per variant) and
                       jacobians_vs_time.png (relative error vs sim and numeric along the episode)
  DIR/study.csv     -> study.png (per run: error vs sim, cosine vs sim, cost, per variant)
Empty CSV cells (a metric that could not be computed) are skipped.
"""
import csv
import math
import os
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def num(x):
    try:
        v = float(x)
        return v if math.isfinite(v) else None
    except (TypeError, ValueError):
        return None


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def median(vals):
    vals = [v for v in vals if v is not None]
    return statistics.median(vals) if vals else None


METRICS = [("rel_err_vs_numeric", "rel. error vs numeric", True), ("rel_err_vs_sim", "rel. error vs sim", True),
           ("mean_cos_vs_sim", "mean cos vs true motion", False), ("ms", "cost [ms]", True)]


def plot_episode(d):
    rows = read(os.path.join(d, "jacobians.csv"))
    if not rows:
        return
    variants = list(dict.fromkeys(r["variant"] for r in rows))
    fig, axes = plt.subplots(1, len(METRICS), figsize=(4 * len(METRICS), 3.6))
    for ax, (key, label, log) in zip(axes, METRICS):
        vals = [median([num(r[key]) for r in rows if r["variant"] == v]) for v in variants]
        xs = [i for i, v in enumerate(vals) if v is not None and (not log or v > 0)]
        ax.bar([variants[i] for i in xs], [vals[i] for i in xs], color="tab:blue")
        if log:
            ax.set_yscale("log")
        ax.set_title(label + " (median)")
        ax.tick_params(axis="x", rotation=60)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "jacobians_summary.png"), dpi=100)
    plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    for ax, key in zip(axes, ["rel_err_vs_sim", "rel_err_vs_numeric"]):
        for v in variants:
            pts = [(num(r["time_s"]), num(r[key])) for r in rows if r["variant"] == v]
            pts = [(t, e) for t, e in pts if t is not None and e is not None and e > 0]
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=v)
        ax.set_yscale("log")
        ax.set_xlabel("servo time [s]")
        ax.set_ylabel(key)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "jacobians_vs_time.png"), dpi=100)
    plt.close(fig)


def plot_study(d):
    rows = read(os.path.join(d, "study.csv"))
    if not rows:
        return
    runs = list(dict.fromkeys(r["run"] for r in rows))
    variants = list(dict.fromkeys(r["variant"] for r in rows))
    fig, axes = plt.subplots(1, 3, figsize=(15, 4))
    for ax, (key, label, log) in zip(axes, [METRICS[1], METRICS[2], METRICS[3]]):
        for v in variants:
            ys = []
            for run in runs:
                m = [num(r[key]) for r in rows if r["run"] == run and r["variant"] == v]
                ys.append(m[0] if m and m[0] is not None and (not log or m[0] > 0) else float("nan"))
            ax.plot(runs, ys, marker="o", label=v)
        if log:
            ax.set_yscale("log")
        ax.set_title(label)
        ax.tick_params(axis="x", rotation=45)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "study.png"), dpi=100)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    if os.path.exists(os.path.join(d, "jacobians.csv")):
        plot_episode(d)
    if os.path.exists(os.path.join(d, "study.csv")):
        plot_study(d)


if __name__ == "__main__":
    main()
