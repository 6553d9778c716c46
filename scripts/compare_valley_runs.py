#!/usr/bin/env python3
"""Compares `sphflood run` outputs of one scene (issue 28's valley measurements).

For each run folder: flood arrival time and maximum depth at every gauge of the scene (sampled
from flood_arrival_time.tif and max_depth.tif at the gauge's cell), particle count and wall
time from summary.json, and the roughness of the maximum-concentration envelope:
  step  = mean |log10 C_a - log10 C_b| over pairs of 4-neighbour cells both above C_min,
  tv    = the same sum over the wet cells' count (a total variation per cell).
With --reference RUN, arrival times and depths are also given as differences from that run.

  scripts/compare_valley_runs.py --scene data_samples/lefthand_valley/scene.toml \
      --reference OUT_FINE OUT_COARSE OUT_SPLIT

Needs only GDAL's command-line tools (gdal_translate) and the Python standard library.
"""
import argparse
import json
import math
import os
import re
import subprocess
import sys
import tempfile


def read_grid(path):
    """The raster as (rows of floats, x0, y0, cell, nodata) through an ASCII grid."""
    with tempfile.TemporaryDirectory() as tmp:
        asc = os.path.join(tmp, "g.asc")
        subprocess.run(["gdal_translate", "-q", "-of", "AAIGrid", path, asc], check=True)
        header, rows = {}, []
        with open(asc) as f:
            for line in f:
                parts = line.split()
                if len(parts) == 2 and parts[0][0].isalpha():
                    header[parts[0].lower()] = float(parts[1])
                else:
                    rows.append([float(v) for v in parts])
    cell = header.get("cellsize", header.get("dx"))
    x0 = header["xllcorner"]
    y_top = header["yllcorner"] + cell * len(rows)
    return rows, x0, y_top, cell, header.get("nodata_value", -9999.0)


def sample(grid, x, y):
    rows, x0, y_top, cell, nodata = grid
    c, r = int((x - x0) // cell), int((y_top - y) // cell)
    if not (0 <= r < len(rows) and 0 <= c < len(rows[0])):
        return None
    v = rows[r][c]
    return None if v == nodata or math.isnan(v) else v


def roughness(grid, c_min):
    """Mean |step| of log10 C between 4-neighbour wet cells, and the step sum per wet cell."""
    rows, _, _, _, nodata = grid

    def wet(v):
        return v != nodata and not math.isnan(v) and v > c_min

    total, pairs, cells = 0.0, 0, 0
    for r, row in enumerate(rows):
        for c, v in enumerate(row):
            if not wet(v):
                continue
            cells += 1
            for rr, cc in ((r, c + 1), (r + 1, c)):
                if rr < len(rows) and cc < len(row) and wet(rows[rr][cc]):
                    total += abs(math.log10(v) - math.log10(rows[rr][cc]))
                    pairs += 1
    return (total / pairs if pairs else float("nan")), (total / cells if cells else float("nan")), cells


def gauges_of(scene_path):
    text = open(scene_path).read()
    m = re.search(r'gauges\s*=\s*"([^"]*)"', text)
    out = []
    for item in m.group(1).split(";"):
        name, x, y = item.split(",")
        out.append((name, float(x), float(y)))
    return out


def summarize(run, gauges, c_min):
    s = json.load(open(os.path.join(run, "summary.json")))
    arrival = read_grid(os.path.join(run, "flood_arrival_time.tif"))
    depth = read_grid(os.path.join(run, "max_depth.tif"))
    conc = read_grid(os.path.join(run, "max_concentration.tif"))
    step, tv, cells = roughness(conc, c_min)
    refinement = s.get("refinement", {})
    return {
        "run": run,
        "wall_s": s["wall_time_s"],
        "steps": s["steps"],
        "particles": s["particles"],
        "splits": refinement.get("splits", 0),
        "arrival": [sample(arrival, x, y) for _, x, y in gauges],
        "max_depth": [sample(depth, x, y) for _, x, y in gauges],
        "c_step": step,
        "c_tv": tv,
        "c_cells": cells,
    }


def mean_abs_diff(a, b):
    d = [abs(p - q) for p, q in zip(a, b) if p is not None and q is not None]
    return (sum(d) / len(d), len(d)) if d else (float("nan"), 0)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", required=True)
    ap.add_argument("--reference", help="run folder the others are compared with (the fine run)")
    ap.add_argument("--c-min", type=float, default=1e-4, help="wet threshold of the C envelope (kg/m3)")
    ap.add_argument("--json", help="write the table as JSON here")
    ap.add_argument("runs", nargs="+")
    a = ap.parse_args()
    gauges = gauges_of(a.scene)
    runs = ([a.reference] if a.reference else []) + a.runs
    res = [summarize(r, gauges, a.c_min) for r in runs]
    ref = res[0] if a.reference else None
    fmt = lambda v: "-" if v is None else f"{v:.1f}"
    print("gauge  " + "  ".join(os.path.basename(r["run"].rstrip("/")) for r in res))
    for k, (name, _, _) in enumerate(gauges):
        print(f"{name:6s} " + "  ".join(f"{fmt(r['arrival'][k])}s/{fmt(r['max_depth'][k])}m" for r in res))
    for r in res:
        line = (f"{os.path.basename(r['run'].rstrip('/'))}: wall {r['wall_s']:.1f} s, steps {r['steps']}, "
                f"particles {r['particles']['initial']} -> {r['particles']['final']}, splits {r['splits']}, "
                f"C step {r['c_step']:.4f}, C tv/cell {r['c_tv']:.4f} ({r['c_cells']} cells)")
        if ref is not None and r is not ref:
            da, na = mean_abs_diff(r["arrival"], ref["arrival"])
            dd, nd = mean_abs_diff(r["max_depth"], ref["max_depth"])
            line += f"; vs reference: mean |d arrival| {da:.1f} s ({na} gauges), mean |d max depth| {dd:.2f} m"
        print(line)
    if a.json:
        json.dump(res, open(a.json, "w"), indent=1)


if __name__ == "__main__":
    sys.exit(main())
