#!/usr/bin/env python3
"""Work-precision plot of a `sphflood verify` run: E1 against wall seconds, log-log, one line per
case, the observed convergence order (least-squares slope of log E1 against log spacing over the
case's spacings) in the legend. Records without a positive E1 (no exact field, or an error of
exactly zero) cannot sit on log axes and are left out.

Usage: plot_verification.py verification.json error_vs_runtime.png
Exit codes: 0 written; 2 bad arguments or unreadable JSON; 3 matplotlib is not installed.
"""
import json
import math
import os
import sys


def fitted_order(points):
    """Slope of log E1 against log spacing over the case's records (None for fewer than two)."""
    if len(points) < 2:
        return None
    xs = [math.log(p["spacing_m"]) for p in points]
    ys = [math.log(p["e1"]) for p in points]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    if sxx == 0.0:
        return None
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    source, target = argv[1], argv[2]
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("plot_verification.py: matplotlib is not installed (Debian: python3-matplotlib)", file=sys.stderr)
        return 3
    try:
        with open(source, encoding="utf-8") as f:
            doc = json.load(f)
        records, level = doc["records"], doc.get("level", "?")
    except (OSError, ValueError, KeyError) as e:
        print(f"plot_verification.py: cannot read the records of {source}: {e}", file=sys.stderr)
        return 2

    by_case = {}
    for r in records:
        # Only records with a positive E1 and time can sit on log axes.
        if r.get("e1") is not None and r["e1"] > 0 and r.get("wall_s", 0) > 0:
            by_case.setdefault(r["case"], []).append(r)

    fig, ax = plt.subplots(figsize=(13, 7))
    markers = "os^vD<>pP*Xh"
    styles = ["-", "--", "-.", ":"]
    colours = plt.get_cmap("tab20").colors  # twenty distinct colours, one per case
    for k, (name, points) in enumerate(by_case.items()):
        points.sort(key=lambda p: -p["spacing_m"])
        order = fitted_order(points)
        label = f"{name} (order {order:.2f})" if order is not None else f"{name} (one resolution)"
        ax.loglog([p["wall_s"] for p in points], [p["e1"] for p in points],
                  marker=markers[k % len(markers)], linestyle=styles[(k // len(colours)) % len(styles)],
                  color=colours[k % len(colours)], label=label)
    ax.set_xlabel("wall time (s)")
    ax.set_ylabel("E1 (relative L1 error)")
    ax.set_title(f"sphflood verify ({level} level): E1 against run time, coarse to fine along each line; "
                 "order = fitted slope of log E1 against log spacing", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    if by_case:
        # Beside the axes: with twenty cases a legend inside would hide the lines.
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    fig.tight_layout()
    # Written beside the target and renamed, so a failure leaves no half-written image.
    tmp = target + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, target)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
