#!/usr/bin/env python3
"""Opens a suite's report.html from disk in headless Debian chromium and checks what a reader
would see: every <img> of the page loaded (the page's load handler writes
<body data-images="loaded/total">, read back with --dump-dom), and a full-window screenshot is
not blank (many non-white pixels, the figures' green and red among them).
The same for a sweep's page (the `smoke` sweep: cells have no rmse.png, their RMSE plots are
inline SVG). Negative control: a copy of the page without its image files must report fewer
loaded images.
Exit 77 (ctest skip) with a message when chromium is not installed.
Usage: report_browser_check.py SOFTBENCH SUITE_YAML OUT_DIR [SWEEP]"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from png_io import png_pixels  # noqa: E402

softbench, suite, out = sys.argv[1:4]
sweep = sys.argv[4] if len(sys.argv) > 4 else None
chromium = shutil.which("chromium") or shutil.which("chromium-browser")
if not chromium:
    print("SKIP: chromium not installed (scripts/install-deps.sh installs it)")
    sys.exit(77)

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def browse(url, *extra):
    with tempfile.TemporaryDirectory() as profile:
        r = subprocess.run([chromium, *FLAGS, f"--user-data-dir={profile}", *extra, url], capture_output=True,
                           text=True, timeout=180)
    return r


def loaded_images(page):
    r = browse("file://" + os.path.abspath(page), "--virtual-time-budget=10000", "--dump-dom")
    m = re.search(r'<body[^>]*data-images="(\d+)/(\d+)"', r.stdout)
    if not m:
        raise SystemExit(f"{page}: no data-images attribute in the DOM (load handler did not run):\n"
                         f"{r.stdout[:2000]}\n{r.stderr[-2000:]}")
    return int(m.group(1)), int(m.group(2))


shutil.rmtree(out, ignore_errors=True)
env = dict(os.environ, GALLIUM_DRIVER="llvmpipe", LP_NUM_THREADS="0")
r = subprocess.run([softbench, "suite", suite, "--out", out, "--jobs", "2"], capture_output=True, text=True, env=env,
                   timeout=900)
print(r.stderr)
if r.returncode not in (0, 1):  # 1: the suite's strict row fails its gate, by design
    raise SystemExit(f"softbench suite exited {r.returncode}")
page = os.path.join(out, "report.html")
html = open(page).read()
n_img = len(re.findall(r"<img ", html))
figures = sum(len(re.findall(rf"/{f}'", html)) for f in ("desired.png", "initial.png", "final.png", "rmse.png"))
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


check(figures >= 8, f"the page links each episode's figures and RMSE plot ({figures} links)")
check("sheet-strict" in html and "expected converged" in html, "the failing row and its gate message are on the page")
loaded, total = loaded_images(page)
check(total == n_img and loaded == total and total > 0, f"every image loaded in chromium: {loaded}/{total} of {n_img}")

shot = os.path.join(out, "report_screenshot.png")
browse("file://" + os.path.abspath(page), f"--screenshot={shot}", "--window-size=1280,2000", "--virtual-time-budget=10000")
w, h, bpp, rows = png_pixels(shot)
non_white = green = red = 0
for row in rows[::4]:
    for x in range(0, w * bpp, 4 * bpp):
        R, G, B = row[x], row[x + 1], row[x + 2]
        if R < 235 or G < 235 or B < 235:
            non_white += 1
        if G > 120 and G > R + 40 and G > B + 40:
            green += 1
        if R > 120 and R > G + 50 and R > B + 50:
            red += 1
samples = len(rows[::4]) * len(range(0, w * bpp, 4 * bpp))
check((w, h) == (1280, 2000), f"screenshot size {w}x{h}")
check(non_white > 0.05 * samples, f"screenshot is not blank: {non_white} of {samples} sampled pixels drawn")
check(green > 100 and red > 100, f"figures visible: {green} green and {red} red sampled pixels")

if sweep:
    sweep_out = os.path.join(out, "sweep")
    r = subprocess.run([softbench, "sweep", sweep, "--out", sweep_out, "--jobs", "2", "--no-plots"],
                       capture_output=True, text=True, env=env, timeout=900)
    print(r.stderr)
    check(r.returncode == 0, f"softbench sweep exited {r.returncode}")
    spage = os.path.join(sweep_out, "report.html")
    shtml = open(spage).read() if os.path.exists(spage) else ""
    s_loaded, s_total = loaded_images(spage) if shtml else (0, -1)
    n_cells = shtml.count("<div class=ep ")
    check(n_cells == 4 and shtml.count("<svg class=plot") == n_cells,
          f"sweep page: {n_cells} cells, each with an inline RMSE plot")
    check(s_total == len(re.findall(r"<img ", shtml)) and s_loaded == s_total and s_total >= 3 * n_cells > 0,
          f"sweep page: every image loaded in chromium: {s_loaded}/{s_total}")

# Negative control: the same page without its images.
bare = os.path.join(out, "bare")
os.makedirs(bare)
shutil.copy(page, bare)
bl, bt = loaded_images(os.path.join(bare, "report.html"))
check(bt == total and bl < bt, f"negative control: without the image files {bl}/{bt} loaded")
if failures:
    sys.exit(1)
