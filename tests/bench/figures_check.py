#!/usr/bin/env python3
"""Checks an episode's shape figures explain themselves (pixels, standard library only):
  - a title line (dark text) in the top band of every figure, and on final.png a second line,
    the caption (status and true RMSE), in the status colour (green converged, red otherwise);
  - a legend in the bottom band with a swatch of each colour drawn: current (green, not on
    desired.png), desired (red), tracked lattice (blue), grippers (grey);
  - the object fills most of the frame: the drawn pixels between the bands span >= 70 % of the
    width or of the band's height.
Usage: figures_check.py EPISODE_DIR"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from png_io import png_pixels  # noqa: E402

TITLE_BAND, LEGEND_BAND = 56, 40  # bench/src/figures.cpp kTitleBand, kLegendBand
SWATCH = {"green": (38, 179, 64), "red": (217, 38, 38), "blue": (13, 38, 191), "grey": (140, 140, 153)}
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def px(rows, bpp, x, y):
    r = rows[y]
    return r[x * bpp], r[x * bpp + 1], r[x * bpp + 2]


def near(c, ref, tol=40):
    return all(abs(a - b) <= tol for a, b in zip(c, ref))


d = sys.argv[1]
for name in ("desired.png", "initial.png", "final.png"):
    path = os.path.join(d, name)
    if not os.path.exists(path):
        check(False, f"{name} exists")
        continue
    w, h, bpp, rows = png_pixels(path)
    dark = sum(1 for y in range(4, 30) for x in range(0, w // 2) if max(px(rows, bpp, x, y)) < 80)
    check(dark > 150, f"{name}: title text in the top band ({dark} dark pixels)")
    if name == "final.png":
        cap = sum(1 for y in range(30, 54) for x in range(0, w // 2)
                  if (lambda c: (c[0] > 150 and c[1] < 60) or (c[1] > 100 and c[0] < 60))(px(rows, bpp, x, y)))
        check(cap > 100, f"{name}: caption (status, true RMSE) in the status colour ({cap} pixels)")
    # The legend swatches are 16x16 squares of exactly the legend colour (over white).
    found = {k: 0 for k in SWATCH}
    for y in range(h - LEGEND_BAND, h):
        for x in range(w):
            c = px(rows, bpp, x, y)
            for k, ref in SWATCH.items():
                if near(c, ref, 12):
                    found[k] += 1
    # The semi-transparent desired colour appears lighter in the legend of initial/final.
    if name != "desired.png":
        found["red"] += sum(1 for y in range(h - LEGEND_BAND, h) for x in range(w)
                            if near(px(rows, bpp, x, y), (236, 167, 167), 14))
    want = ["red", "blue", "grey"] + ([] if name == "desired.png" else ["green"])
    check(all(found[k] >= 100 for k in want), f"{name}: legend swatches {found} (need {want})")
    # Drawn extent between the bands (background white).
    xs, ys = [], []
    for y in range(TITLE_BAND, h - LEGEND_BAND, 2):
        for x in range(0, w, 2):
            if min(px(rows, bpp, x, y)) < 235:
                xs.append(x)
                ys.append(y)
    fx = (max(xs) - min(xs)) / w if xs else 0
    fy = (max(ys) - min(ys)) / (h - TITLE_BAND - LEGEND_BAND) if ys else 0
    check(max(fx, fy) >= 0.7, f"{name}: the object fills the frame ({fx:.0%} of the width, {fy:.0%} of the height)")
if failures:
    sys.exit(1)
