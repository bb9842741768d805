#!/usr/bin/env python3
"""Plots of `softbench perf` (perf.json in DIR): fps.png (track + servo FPS per task),
stages.png (per-stage cost of each task), scaling.png (time vs object points, lattice nodes,
grippers). Usage: plot_perf.py DIR. Needs matplotlib (Agg backend, no display)."""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def val(x):
    return float("nan") if x is None else float(x)


def main(d):
    with open(os.path.join(d, "perf.json")) as f:
        r = json.load(f)
    tasks = r.get("tasks", [])
    if tasks:
        names = [t["scenario"] for t in tasks]
        fig, ax = plt.subplots(figsize=(max(6, 0.5 * len(names)), 4))
        ax.bar(names, [val(t["fps_track_servo"]) for t in tasks], color="tab:blue")
        ax.axhline(1000, color="tab:red", ls="--", lw=1, label="target 1000 FPS")
        ax.set_yscale("log")
        ax.set_ylabel("track + servo FPS (wall, one core)")
        ax.set_title("Per-frame controller rate of the shipped tasks")
        ax.legend()
        plt.setp(ax.get_xticklabels(), rotation=45, ha="right")
        fig.tight_layout()
        fig.savefig(os.path.join(d, "fps.png"), dpi=110)
        plt.close(fig)

        stages = ["filter", "visibility", "icp", "correspondences", "arap", "jacobian", "control"]
        fig, ax = plt.subplots(figsize=(max(6, 0.5 * len(names)), 4))
        bottom = [0.0] * len(tasks)
        for s in stages:
            h = [max(0.0, val(t["ms"].get(s)) if t["ms"].get(s) is not None else 0.0) for t in tasks]
            ax.bar(names, h, bottom=bottom, label=s)
            bottom = [b + x for b, x in zip(bottom, h)]
        ax.set_yscale("symlog", linthresh=0.1)
        ax.set_ylabel("median ms per servo frame (wall)")
        ax.set_title("Per-stage cost (sim and render excluded)")
        ax.legend(fontsize=7, ncol=2)
        plt.setp(ax.get_xticklabels(), rotation=45, ha="right")
        fig.tight_layout()
        fig.savefig(os.path.join(d, "stages.png"), dpi=110)
        plt.close(fig)

    sc = r.get("scaling", {})
    fig, axs = plt.subplots(1, 3, figsize=(14, 4))
    pts = sc.get("object_points", [])
    if pts:
        x = [p["object_points"] for p in pts]
        axs[0].plot(x, [val(p["tracking_ms"]) for p in pts], "o-", label="tracking")
        axs[0].plot(x, [val(p["servo_step_ms"]) for p in pts], "s-", label="servo step (exact J_sp + control)")
        axs[0].set_xscale("log")
        axs[0].set_yscale("log")
        axs[0].set_xlabel("object points")
    lat = sc.get("lattice", [])
    if lat:
        x = [p["lattice_nodes"] for p in lat]
        axs[1].plot(x, [val(p["tracking_ms"]) for p in lat], "o-", label="tracking")
        axs[1].plot(x, [val(p["exact_ms"]) for p in lat], "s-", label="exact (J_sg + J_sp)")
        axs[1].plot(x, [val(p["exact_sp_ms"]) for p in lat], "^-", label="exact J_sp")
        for p in lat:
            axs[1].annotate("{}x{}x{}".format(*p["lattice"]), (p["lattice_nodes"], val(p["tracking_ms"])), fontsize=7)
        axs[1].set_xscale("log")
        axs[1].set_yscale("log")
        axs[1].set_xlabel("lattice nodes")
    grp = sc.get("grippers", [])
    if grp:
        x = [p["grippers"] for p in grp]
        for k, lab, m in [("exact_ms", "exact", "o-"), ("numeric_ms", "numeric", "s-"),
                          ("exact_sp_ms", "exact J_sp", "^--"), ("numeric_sp_ms", "numeric J_sp", "v--")]:
            axs[2].plot(x, [val(p[k]) for p in grp], m, label=lab)
        axs[2].set_yscale("log")
        axs[2].set_xticks(x)
        axs[2].set_xlabel("grippers (8x8x3 lattice)")
    for ax in axs:
        ax.set_ylabel("thread-CPU ms (median)")
        ax.grid(True, which="both", alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
    fig.suptitle("Scaling of the controller stages (synthetic sheet, 424x240 depth)")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "scaling.png"), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_perf.py DIR")
    main(sys.argv[1])
