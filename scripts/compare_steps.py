#!/usr/bin/env python3
"""Compares the steps.csv files of two results folders (episodes, suites or sweeps), cell by
cell, in every column both have (matched by name), timing columns (ms_*) aside.

Usage: scripts/compare_steps.py OLD NEW [--rename old=new ...]
  --rename maps a column name of OLD to its name in NEW (e.g. lattice_rmse_m=estimate_rmse_m).
Exit status 0 when every common column is equal, 1 otherwise (the first differences printed).
"""
import argparse
import csv
import pathlib
import sys


def table(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--rename", action="append", default=[])
    a = ap.parse_args()
    rename = dict(r.split("=", 1) for r in a.rename)
    old, new = pathlib.Path(a.old), pathlib.Path(a.new)
    files = sorted(p.relative_to(old) for p in old.rglob("steps.csv"))
    if not files:
        print(f"no steps.csv under {old}")
        return 1
    bad = 0
    for rel in files:
        if not (new / rel).exists():
            print(f"{rel}: missing in {new}")
            bad += 1
            continue
        ho, ro = table(old / rel)
        hn, rn = table(new / rel)
        cols = [(i, hn.index(rename.get(c, c))) for i, c in enumerate(ho)
                if not c.startswith("ms_") and rename.get(c, c) in hn]
        diffs = []
        if len(ro) != len(rn):
            diffs.append(f"{len(ro)} rows vs {len(rn)}")
        for k, (x, y) in enumerate(zip(ro, rn)):
            for i, j in cols:
                if x[i] != y[j]:
                    diffs.append(f"row {k + 1} {ho[i]}: {x[i]!r} vs {y[j]!r}")
        missing = [c for c in ho if not c.startswith("ms_") and rename.get(c, c) not in hn]
        status = "equal" if not diffs else f"{len(diffs)} differences, first: {diffs[0]}"
        print(f"{rel}: {len(cols)} columns compared{' (not in new: ' + ', '.join(missing) + ')' if missing else ''}: {status}")
        bad += bool(diffs)
    print(f"{len(files) - bad} of {len(files)} equal")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
