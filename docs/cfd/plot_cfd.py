#!/usr/bin/env python3
"""Renders the figures of docs/cfd.md as SVG from the CSVs the slow validation tests write
(AEROBLOCKS_CFD_OUT=<dir>) and the recorded BACT runs. Standard library only.

usage: plot_cfd.py <csv dir> <output dir>
"""
import csv
import math
import os
import sys

COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#555555"]


def read(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def nice_ticks(lo, hi, n=6):
    span = hi - lo if hi > lo else 1.0
    raw = span / n
    mag = 10 ** math.floor(math.log10(raw))
    step = min((m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw), default=mag)
    start = math.ceil(lo / step) * step
    ticks = []
    t = start
    while t <= hi + 1e-12 * span:
        ticks.append(round(t, 12))
        t += step
    return ticks


def svg_plot(path, series, xlabel, ylabel, title, invert_y=False, width=640, height=420):
    """series: list of (label, xs, ys, style) with style 'line', 'dots' or 'dash'."""
    xs = [x for s in series for x in s[1]]
    ys = [y for s in series for y in s[2]]
    x0, x1 = min(xs), max(xs)
    y0, y1 = min(ys), max(ys)
    pad = 0.05 * (y1 - y0 or 1.0)
    y0, y1 = y0 - pad, y1 + pad
    L, R, T, B = 70, 20, 40, 55
    W, H = width - L - R, height - T - B

    def px(x):
        return L + (x - x0) / (x1 - x0 or 1.0) * W

    def py(y):
        f = (y - y0) / (y1 - y0 or 1.0)
        return T + (f if invert_y else 1.0 - f) * H

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" font-family="sans-serif" font-size="12">',
           f'<rect width="{width}" height="{height}" fill="white"/>',
           f'<text x="{width / 2}" y="22" text-anchor="middle" font-size="14">{title}</text>',
           f'<rect x="{L}" y="{T}" width="{W}" height="{H}" fill="none" stroke="black"/>']
    for t in nice_ticks(x0, x1):
        out.append(f'<line x1="{px(t):.1f}" y1="{T}" x2="{px(t):.1f}" y2="{T + H}" stroke="#ddd"/>')
        out.append(f'<text x="{px(t):.1f}" y="{T + H + 16}" text-anchor="middle">{t:g}</text>')
    for t in nice_ticks(y0, y1):
        out.append(f'<line x1="{L}" y1="{py(t):.1f}" x2="{L + W}" y2="{py(t):.1f}" stroke="#ddd"/>')
        out.append(f'<text x="{L - 6}" y="{py(t) + 4:.1f}" text-anchor="end">{t:g}</text>')
    out.append(f'<text x="{L + W / 2}" y="{height - 12}" text-anchor="middle">{xlabel}</text>')
    out.append(f'<text x="16" y="{T + H / 2}" text-anchor="middle" transform="rotate(-90 16 {T + H / 2})">{ylabel}</text>')
    for k, (label, sx, sy, style) in enumerate(series):
        color = COLORS[k % len(COLORS)]
        if style == "dots":
            for x, y in zip(sx, sy):
                out.append(f'<circle cx="{px(x):.1f}" cy="{py(y):.1f}" r="2" fill="{color}"/>')
        else:
            pts = " ".join(f"{px(x):.1f},{py(y):.1f}" for x, y in zip(sx, sy))
            dash = ' stroke-dasharray="6,4"' if style == "dash" else ""
            out.append(f'<polyline points="{pts}" fill="none" stroke="{color}" stroke-width="1.5"{dash}/>')
        ly = T + 16 + 16 * k
        out.append(f'<line x1="{L + W - 215}" y1="{ly - 4}" x2="{L + W - 195}" y2="{ly - 4}" stroke="{color}" stroke-width="2"/>')
        out.append(f'<text x="{L + W - 190}" y="{ly}">{label}</text>')
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")
    print("wrote", path)


def surface_sides(rows, ykey):
    up = sorted((float(r["x_over_c"]), float(r["Cp"])) for r in rows if float(r[ykey]) > 0)
    lo = sorted((float(r["x_over_c"]), float(r["Cp"])) for r in rows if float(r[ykey]) <= 0)
    return up, lo


def main(src, dst):
    os.makedirs(dst, exist_ok=True)
    peer = "/work/shared/peers/openfoam_naca0012/of_cp_M080_a125.csv"
    series = []
    for name, label in (("cp_M080_a125_160x64.csv", "Euler 160x64"), ("cp_M080_a125_320x128.csv", "Euler 320x128")):
        p = os.path.join(src, name)
        if os.path.exists(p):
            up, lo = surface_sides(read(p), "y_over_c")
            pts = up + list(reversed(lo))
            series.append((label, [x for x, _ in pts], [c for _, c in pts], "line"))
    if os.path.exists(peer):
        up, lo = surface_sides(read(peer), "z_over_c")
        pts = up + lo
        series.append(("OpenFOAM rhoCentralFoam", [x for x, _ in pts], [c for _, c in pts], "dots"))
    if series:
        svg_plot(os.path.join(dst, "cp_M080_a125.svg"), series, "x/c", "C_p (negative up)",
                 "NACA 0012, M 0.8, alpha 1.25 deg", invert_y=True)

    for name, title in (("ct5_160x64_64.csv", "AGARD CT5, 160x64, 64 steps per cycle"),):
        p = os.path.join(src, name)
        if not os.path.exists(p):
            continue
        rows = read(p)
        last = [r for r in rows if float(r["cycle"]) >= float(rows[-1]["cycle"]) - 1.0 - 1e-9]
        a = [float(r["alpha_deg"]) for r in last]
        svg_plot(os.path.join(dst, "ct5_cl_loop.svg"), [("C_L, last cycle", a, [float(r["CL"]) for r in last], "line")],
                 "alpha (deg)", "C_L", title)
        svg_plot(os.path.join(dst, "ct5_cm_loop.svg"), [("C_M (c/4), last cycle", a, [float(r["CM"]) for r in last], "line")],
                 "alpha (deg)", "C_M", title)
    series = []
    for per in (32, 64, 128):
        p = os.path.join(src, f"ct5_96x32_{per}.csv")
        if os.path.exists(p):
            rows = read(p)
            last = [r for r in rows if float(r["cycle"]) >= float(rows[-1]["cycle"]) - 1.0 - 1e-9]
            series.append((f"{per} steps/cycle", [float(r["alpha_deg"]) for r in last], [float(r["CL"]) for r in last],
                           "line"))
    if series:
        svg_plot(os.path.join(dst, "ct5_dt_study.svg"), series, "alpha (deg)", "C_L",
                 "CT5 on 96x32: time-step halving")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
