#!/usr/bin/env python3
"""Plots of a sweep folder (from <dir>/sweep.json, written by `softbench sweep` / `merge`).

For every swept parameter P: <dir>/sweep_<P>.png with three panels against P -- final true
shape RMSE [mm], time to threshold [s], and success rate -- one line per variant (a variant =
scenario + the values of the other swept keys; seeds are averaged: median of the metrics, mean
of the success). Numeric P: log x axis when its values span more than a decade; otherwise P's
values are categories in sweep order.
Usage: plot_sweep.py RESULTS_DIR. Exits 2 (and the caller warns) if matplotlib is missing."""
import json
import os
import statistics
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib not available (apt-get install python3-matplotlib)", file=sys.stderr)
    sys.exit(2)


def as_float(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return None


def metric(row, name):
    s = row["summary"]
    if name == "final_mm":
        v = (s.get("shape_rmse_m") or {}).get("final")
        return None if v is None else v * 1e3
    if name == "ttt":
        return s.get("time_to_threshold_s")
    return 1.0 if row["success"] else 0.0


def short(key):
    return key.rsplit(".", 1)[-1]


def plot_parameter(d, sweep, key, rows):
    others = [k for k in sweep["parameters"] if k != key]
    values = []  # P's values in sweep order
    for r in rows:
        v = r["parameters"][key]
        if v not in values:
            values.append(v)
    # Cells that leave P unset (~, e.g. the ARAP variants of the mismatch sweep) are drawn as
    # horizontal reference lines when P is numeric.
    set_values = [v for v in values if v is not None]
    numeric = len(set_values) > 1 and all(as_float(v) is not None for v in set_values)
    if numeric:
        values = set_values
        pos = {v: as_float(v) for v in values}
    else:
        pos = {v: i for i, v in enumerate(values)}
    variants = {}
    for r in rows:
        label = r["scenario"] + "".join(f", {short(k)}={r['parameters'][k]}" for k in others
                                       if r["parameters"][k] is not None)
        variants.setdefault(label, {}).setdefault(r["parameters"][key], []).append(r)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    panels = [("final_mm", "final true RMSE [mm]", statistics.median),
              ("ttt", "time to threshold [s]", statistics.median),
              ("success", "success rate", statistics.mean)]
    for ax, (m, ylabel, agg) in zip(axes, panels):
        for i, (label, by_value) in enumerate(variants.items()):
            color = f"C{i % 10}"
            if numeric and list(by_value) == [None]:
                vals = [metric(r, m) for r in by_value[None]]
                vals = [x for x in vals if x is not None]
                if vals:
                    ax.axhline(agg(vals), ls="--", lw=1.2, label=label + " (unset)", color=color)
                continue
            xs, ys = [], []
            for v in values:
                vals = [metric(r, m) for r in by_value.get(v, [])]
                vals = [x for x in vals if x is not None]
                if vals:
                    xs.append(pos[v])
                    ys.append(agg(vals))
            if xs:
                ax.plot(xs, ys, "o-", label=label, color=color)
        if numeric:
            pos_vals = [p for p in pos.values() if p > 0]
            if len(pos_vals) == len(pos) and max(pos_vals) / min(pos_vals) > 10:
                ax.set_xscale("log")
        else:
            ax.set_xticks(list(pos.values()))
            ax.set_xticklabels([str(v) for v in values], rotation=30, ha="right")
        if m == "success":
            ax.set_ylim(-0.05, 1.05)
        else:
            ax.set_ylim(bottom=0)  # small differences should look small
        ax.set(xlabel=key, ylabel=ylabel)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle(f"sweep {sweep['sweep']}: {short(key)}")
    fig.tight_layout()
    out = os.path.join(d, f"sweep_{short(key)}.png")
    fig.savefig(out + ".tmp.png", dpi=110)
    os.replace(out + ".tmp.png", out)  # atomic, like every results file
    plt.close(fig)


def main():
    d = sys.argv[1]
    with open(os.path.join(d, "sweep.json")) as f:
        sweep = json.load(f)
    rows = sweep["rows"]
    if not rows or not sweep["parameters"]:
        return 0
    for key in sweep["parameters"]:
        plot_parameter(d, sweep, key, rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
