#!/usr/bin/env python3
"""One static page per suite or sweep: <dir>/report.html (standard library only).

The page holds the table (status, true RMSE, the controller's estimate, time to threshold, gate),
the failures with their messages, and per episode its RMSE plot (rmse.png, or an inline SVG
drawn from steps.csv when there is none, e.g. sweep cells) and its shape figures
(desired/initial/final.png). Images are relative links: open the file from disk, or copy the
folder. When the page has loaded, <body data-images="loaded/total"> says how many images
loaded (tests read it through a headless browser).
Usage: plot_report.py DIR (a suite folder with summary.json or a sweep folder with sweep.json)"""
import csv
import html
import json
import math
import os
import sys


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def num(x):
    return float(x) if isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) else None


def mm(x):
    v = num(x)
    return f"{v * 1e3:.1f}" if v is not None else "–"


def sec(x):
    v = num(x)
    return f"{v:.2f}" if v is not None else "–"


def get(d, *keys):
    for k in keys:
        if not isinstance(d, dict) or k not in d:
            return None
        d = d[k]
    return d


def esc(s):
    return html.escape(str(s), quote=True)


def svg_plot(folder, threshold):
    """Inline SVG of the true RMSE (green) and the estimate (blue) vs time from steps.csv."""
    path = os.path.join(folder, "steps.csv")
    try:
        with open(path) as f:
            rows = list(csv.DictReader(f))
    except OSError:
        return "<p class=note>no steps.csv</p>"
    if not rows:
        return "<p class=note>steps.csv is empty</p>"
    est_key = "estimate_rmse_m" if "estimate_rmse_m" in rows[0] else "lattice_rmse_m"

    def col(k):
        out = []
        for r in rows:
            try:
                v = float(r.get(k) or "nan")
            except ValueError:
                v = float("nan")
            out.append(v if math.isfinite(v) else None)
        return out
    t = col("time_s")
    series = [("#2ca02c", col("shape_rmse_m")), ("#1f77b4", col(est_key))]
    vals = [v for _, s in series for v in s if v is not None]
    if not vals or t[0] is None:
        return "<p class=note>no RMSE values yet</p>"
    W, H, P = 360, 150, 28
    t0, t1 = t[0], t[-1] if t[-1] != t[0] else t[0] + 1
    vmax = max(vals + ([threshold] if threshold else [])) * 1.05 or 1

    def xy(ti, v):
        return (P + (ti - t0) / (t1 - t0) * (W - P - 6), H - P + 6 - v / vmax * (H - P))
    parts = [f'<svg class=plot width="{W}" height="{H}" viewBox="0 0 {W} {H}" role="img">',
             f'<rect x="{P}" y="6" width="{W - P - 6}" height="{H - P}" fill="#fafafa" stroke="#ccc"/>']
    for colour, s in series:
        pts = " ".join(f"{x:.1f},{y:.1f}" for x, y in (xy(ti, v) for ti, v in zip(t, s) if v is not None))
        if pts:
            parts.append(f'<polyline fill="none" stroke="{colour}" stroke-width="1.5" points="{pts}"/>')
    if threshold:
        _, y = xy(t0, threshold)
        parts.append(f'<line x1="{P}" x2="{W - 6}" y1="{y:.1f}" y2="{y:.1f}" stroke="#000" stroke-dasharray="4 3"/>')
    parts.append(f'<text x="4" y="{H - 8}" font-size="9">0 to {t1:.1f} s, 0 to {vmax * 1e3:.0f} mm: '
                 'green true RMSE, blue estimate, dashed threshold</text></svg>')
    return "".join(parts)


def threshold_of(folder, summary):
    thr = num(get(summary, "threshold_m"))
    if thr:
        return thr
    try:
        with open(os.path.join(folder, "scenario.resolved.yaml")) as f:
            in_stop = False
            for line in f:
                if not line.startswith((" ", "\t")):
                    in_stop = line.startswith("stop:")
                elif in_stop and line.strip().startswith("threshold:"):
                    return float(line.split(":", 1)[1])
    except (OSError, ValueError):
        pass
    return None


STATUS_CLASS = {"converged": "ok", "stalled": "warn", "timeout": "warn", "interrupted": "warn"}


def episode_rows(kind, d):
    """[(name, folder, summary, gate_ok, gate_message)] and a header dict."""
    out = []
    if kind == "suite":
        j = read_json(os.path.join(d, "summary.json"))
        if j is None:
            raise SystemExit(f"{d}/summary.json: missing or unreadable")
        failures = {(f.get("task"), f.get("seed")): f.get("reason", "") for f in get(j, "gates", "failures") or []}
        tasks = [e.get("task") for e in j.get("episodes", [])]
        for e in j.get("episodes", []):
            task, seed = e.get("task", e.get("scenario", "?")), e.get("seed")
            folder = e.get("folder") or (f"{task}-s{seed}" if tasks.count(task) > 1 else task)
            reason = failures.get((task, seed))
            out.append((f"{task}" + (f" seed {seed}" if tasks.count(task) > 1 else ""), folder, e, reason is None,
                        reason or ""))
        planned = j.get("episodes_planned", len(out))
        head = {"title": f"Suite {j.get('suite', '?')}", "meta": j.get("meta", {}), "planned": planned,
                "finished": j.get("episodes_finished", len(out)), "missing": j.get("episodes_missing", []),
                "passed": get(j, "gates", "passed"), "complete": j.get("complete", True),
                "interrupted": j.get("interrupted", False), "gate_word": "gate"}
    else:
        j = read_json(os.path.join(d, "sweep.json"))
        if j is None:
            raise SystemExit(f"{d}/sweep.json: missing or unreadable")
        for r in j.get("rows", []):
            params = ", ".join(f"{k.rsplit('.', 1)[-1]}={v}" for k, v in (r.get("parameters") or {}).items())
            name = f"{r.get('scenario', '?')} {params} seed {r.get('seed')}".strip()
            out.append((name, r.get("cell"), r.get("summary") or {}, bool(r.get("success")), r.get("gate_message", "")))
        total, done = j.get("cells_total", len(out)), j.get("cells_done", len(out))
        head = {"title": f"Sweep {j.get('sweep', '?')}" + (f" (shard {j['shard']})" if j.get("shard") else ""),
                "meta": j.get("meta", {}), "planned": total, "finished": done, "missing": [],
                "passed": None, "complete": done == total, "interrupted": False, "gate_word": "success"}
    return out, head


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    d = sys.argv[1]
    kind = "sweep" if os.path.exists(os.path.join(d, "sweep.json")) else "suite"
    rows, head = episode_rows(kind, d)
    meta = head["meta"] or {}
    n_fail = sum(1 for r in rows if not r[3])
    if not head["complete"]:
        verdict, vclass = (f"INCOMPLETE: {head['finished']} of {head['planned']} planned episodes finished"
                           + (" (interrupted)" if head["interrupted"] else "")), "bad"
    elif kind == "suite":
        verdict, vclass = (("Gates passed", "ok") if head["passed"] else (f"Gates FAILED ({n_fail} of {len(rows)})", "bad"))
    else:
        verdict, vclass = f"{len(rows) - n_fail} of {len(rows)} cells succeeded", "ok" if n_fail == 0 else "warn"

    h = ["<!DOCTYPE html><html lang=en><head><meta charset=utf-8>",
         f"<title>{esc(head['title'])}</title><style>",
         "body{font-family:sans-serif;margin:20px;color:#222;max-width:1250px}",
         "table{border-collapse:collapse;font-size:13px}td,th{border:1px solid #ccc;padding:3px 7px;text-align:left}",
         "th{background:#eee}.ok{color:#147a14;font-weight:bold}.warn{color:#a66a00;font-weight:bold}",
         ".bad{color:#b01010;font-weight:bold}.verdict{font-size:20px;margin:8px 0}",
         ".ep{border-top:2px solid #ddd;margin-top:18px;padding-top:6px}.figs img{width:250px;margin:2px;",
         "border:1px solid #ddd;vertical-align:top}.figs img.rmse{width:400px}.figs img.overview{width:600px}.note{color:#777;font-size:12px}",
         ".msg{font-family:monospace;font-size:12px;white-space:pre-wrap}</style></head><body>",
         f"<h1>{esc(head['title'])}</h1>",
         f"<div class='verdict {vclass}'>{esc(verdict)}</div>",
         f"<p class=note>built from git {esc(meta.get('git_sha', '?'))}"
         f"{' (dirty build)' if meta.get('git_dirty') else ''}, {esc(meta.get('host', '?'))}, "
         f"started {esc(meta.get('start_time_utc', '?'))}. Planned {head['planned']}, finished {head['finished']}"
         + (f", missing: {esc(', '.join(head['missing']))}" if head["missing"] else "") + ".</p>",
         "<h2>Episodes</h2><table><tr><th>episode</th><th>status</th><th>true RMSE [mm] initial → final</th>",
         "<th>estimate [mm] initial → final</th><th>time to threshold [s]</th>",
         f"<th>{head['gate_word']}</th><th>message</th></tr>"]
    for name, folder, s, ok, why in rows:
        st = s.get("status", "error")
        est = s.get("estimate_rmse_m") or s.get("lattice_rmse_m") or {}
        h.append(f"<tr><td><a href='#{esc(folder)}'>{esc(name)}</a></td>"
                 f"<td class={STATUS_CLASS.get(st, 'bad')}>{esc(st)}</td>"
                 f"<td>{mm(get(s, 'shape_rmse_m', 'initial'))} → {mm(get(s, 'shape_rmse_m', 'final'))}</td>"
                 f"<td>{mm(get(est, 'initial'))} → {mm(get(est, 'final'))}</td>"
                 f"<td>{sec(s.get('time_to_threshold_s'))}</td>"
                 f"<td class={'ok' if ok else 'bad'}>{'pass' if ok else 'FAIL'}</td>"
                 f"<td class=msg>{esc(why or s.get('message', ''))}</td></tr>")
    h.append("</table>")
    fails = [r for r in rows if not r[3] or r[2].get("status") in ("error", "diverged", "tracking_lost", "timeout")]
    h.append(f"<h2>Failures ({len(fails)})</h2>")
    if not fails:
        h.append("<p>none</p>")
    for name, folder, s, ok, why in fails:
        log = f" <a href='{esc(folder)}/log.txt'>log.txt</a>" if os.path.exists(os.path.join(d, folder, "log.txt")) else ""
        h.append(f"<p><b>{esc(name)}</b>: {esc(why or 'status ' + s.get('status', 'error'))}{log}"
                 f"<br><span class=msg>{esc(s.get('message', ''))}</span></p>")
    overview = [f for f in ("rmse.png", "fps.png") if os.path.exists(os.path.join(d, f))]
    overview += sorted(f for f in os.listdir(d) if f.startswith("sweep_") and f.endswith(".png"))
    if overview:
        h.append("<h2>Overview</h2><div class=figs>")
        h += [f"<img class=overview src='{esc(f)}' alt='{esc(f)}'>" for f in overview]
        h.append("</div>")
    h.append("<h2>Figures</h2>")
    for name, folder, s, ok, why in rows:
        fd = os.path.join(d, folder)
        h.append(f"<div class=ep id='{esc(folder)}'><h3>{esc(name)} <span class={STATUS_CLASS.get(s.get('status'), 'bad')}>"
                 f"{esc(s.get('status', 'error'))}</span></h3><div class=figs>")
        if os.path.exists(os.path.join(fd, "rmse.png")):
            h.append(f"<img class=rmse src='{esc(folder)}/rmse.png' alt='RMSE vs time of {esc(name)}'>")
        else:
            h.append(svg_plot(fd, threshold_of(fd, s)))
        figs = s.get("figures")
        if not isinstance(figs, list):
            figs = [f for f in ("desired.png", "initial.png", "final.png") if os.path.exists(os.path.join(fd, f))]
        for f in figs:
            if os.path.exists(os.path.join(fd, f)):
                h.append(f"<img src='{esc(folder)}/{esc(f)}' alt='{esc(f)} of {esc(name)}'>")
        if not figs:
            h.append("<p class=note>no shape figures (--no-figures, or the episode ended before the desired shape)</p>")
        h.append("</div></div>")
    h.append("<script>window.addEventListener('load',function(){var im=document.images,n=0;"
             "for(var i=0;i<im.length;i++){if(im[i].complete&&im[i].naturalWidth>0)n++;}"
             "document.body.setAttribute('data-images',n+'/'+im.length);});</script></body></html>")
    tmp = os.path.join(d, f".report.html.tmp-{os.getpid()}")
    with open(tmp, "w") as f:
        f.write("\n".join(h))
    os.replace(tmp, os.path.join(d, "report.html"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
