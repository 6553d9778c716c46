#!/usr/bin/env python3
"""Score the published Kratos runs of the UCL isolated-obstacle dam break against the measurements.

The Kratos ShallowWaterApplication runs (flux correction FC, gradient-jump GJ and residual-viscosity
RV shock capturing, dry bed) are the gauge files of KratosMultiphysics/Examples, branch
shallow/add-res-files, commit 25ab09c575ae569a577e88aa4c159702ed2ab0fd,
shallow_water/use_cases/experiment/data/results/{fc,gj,rv}/gauge_{1..6}.dat. This script prints
their RMS, peaks and arrivals with the metric of `sphflood verify --case lab-isolated-obstacle`
(3001 measured samples over 0-30 s, model interpolated linearly; arrival 0.01 m above the
model's initial downstream state, i.e. 0.01 m on their dry bed) so the table in
src/verify/scene_cases/published_lab_models.hpp can be checked.

  scripts/score_published_lab_models.py PATH_TO_KRATOS_EXAMPLES_GIT [MEASURED_DIR]
"""
import subprocess
import sys

import numpy as np

COMMIT = "25ab09c575ae569a577e88aa4c159702ed2ab0fd"
RESULTS = "shallow_water/use_cases/experiment/data/results"


def first_crossing(t, d, threshold):
    above = np.nonzero(d >= threshold)[0]
    if above.size == 0:
        return float("nan")
    i = above[0]
    if i == 0:
        return t[0]
    return t[i - 1] + (threshold - d[i - 1]) * (t[i] - t[i - 1]) / (d[i] - d[i - 1])


def kratos_series(repo, method, gauge):
    text = subprocess.run(["git", "-C", repo, "show", f"{COMMIT}:{RESULTS}/{method}/gauge_{gauge}.dat"],
                          check=True, capture_output=True, text=True).stdout
    rows = [line.split() for line in text.splitlines() if line and not line.startswith("#")]
    data = np.array(rows, dtype=float)
    return data[:, 0], data[:, 1]


def main():
    repo = sys.argv[1]
    measured_dir = sys.argv[2] if len(sys.argv) > 2 else "tests/data/lab_isolated_obstacle"
    print("| model | gauge | RMS (m) | peak error (m) | arrival (s) | measured arrival (s) | arrival error |")
    print("|---|---|---|---|---|---|---|")
    for method in ("fc", "gj", "rv"):
        rms_all = []
        for gauge in range(1, 7):
            tk, hk = kratos_series(repo, method, gauge)
            m = np.loadtxt(f"{measured_dir}/gauge{gauge}_depth_measured.csv", delimiter=",", skiprows=1)
            tm, hm = m[:, 0], m[:, 1]
            model = np.interp(tm, tk, hk)
            rms = float(np.sqrt(np.mean((model - hm) ** 2)))
            rms_all.append(rms)
            if gauge == 6:
                print(f"| Kratos {method.upper()} | G6 | {rms:.4f} | – | – | – | – |")
                continue
            arrival = first_crossing(tk, hk, 0.01)
            measured = first_crossing(tm, hm, 0.01)
            print(f"| Kratos {method.upper()} | G{gauge} | {rms:.4f} | {hk.max() - hm.max():+.4f} | "
                  f"{arrival:.3f} | {measured:.3f} | {100 * (arrival - measured) / measured:+.1f}% |")
        print(f"| Kratos {method.upper()} | mean | {np.mean(rms_all):.4f} | | | | |")


if __name__ == "__main__":
    main()
