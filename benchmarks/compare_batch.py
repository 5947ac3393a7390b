#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""frfkit identify and batch on the bundled data sets beside a SciPy loop over the same logs.

Runs batch_benchmark (--benchmark_format=json): `frfkit identify` on every log of a
datasets/manifest.csv row without options (its model, the default method), and `frfkit batch`
over the manifest with --jobs 1 and 2. Then, in the same run, the eval-style peer on the same
logs, one core: pandas.read_csv, scipy.signal.csd / welch (H1, 8192-sample Hann segments),
scipy.signal.find_peaks on log |H| for the lowest resonances and anti-resonances, and
scipy.optimize.least_squares (trf) of the two- or three-mass model's complex log residuals from
the peaks' closed-form start. Prints per-log medians, the batch throughput at 1 and 2 jobs and
their ratio (target >= 1.8), and the SciPy loop's time per log over frfkit's (target >= 50x per
core).

Usage: OMP_NUM_THREADS=1 /usr/bin/python3 benchmarks/compare_batch.py [build/benchmarks/batch_benchmark]
"""

import csv
import json
import os
import subprocess
import sys
import time

import numpy as np
import pandas as pd
from scipy.optimize import least_squares
from scipy.signal import csd, find_peaks, welch

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATASETS = os.path.join(ROOT, "datasets")


def plain_logs():
    """(log, model) of each manifest row without options, once per log (batch_benchmark's)."""
    logs, seen = [], set()
    with open(os.path.join(DATASETS, "manifest.csv"), newline="") as f:
        for row in csv.DictReader(f):
            if not row["options"] and row["log"] not in seen:
                seen.add(row["log"])
                logs.append((os.path.join(DATASETS, row["log"]), row["model"]))
    return logs


def motor_frf(p, s):
    """Motor acceleration over torque of the two- or three-mass chain (docs/MATH.md §2-§3)."""
    if len(p) == 4:
        J_m, J_g, k_g, d_g = p
        z = J_g * s**2 + d_g * s + k_g
        return z / (J_m * J_g * s**2 + (J_m + J_g) * (d_g * s + k_g))
    J_m, J_g, J_l, k_g, k_l, d_g, d_l = p
    c_g, c_l = d_g * s + k_g, d_l * s + k_l
    load = J_l * s**2 * c_l / (J_l * s**2 + c_l)           # what the link presents
    gear = c_g * (J_g * s**2 + load) / (c_g + J_g * s**2 + load)
    return 1.0 / (J_m + gear / s**2)                        # s^2 / (J_m s^2 + gear)


def start(model, f, h, res, anti):
    """The closed form of the lowest pairs (docs/MATH.md §8), dampings at zeta 0.02."""
    j_tot = 1.0 / abs(h[0])
    wz, wp = 2 * np.pi * f[anti], 2 * np.pi * f[res]
    if model == "two_mass":
        J_m = j_tot * (wz[0] / wp[0]) ** 2
        J_g = j_tot - J_m
        k_g = J_g * wz[0] ** 2
        return np.array([J_m, J_g, k_g, 0.04 * np.sqrt(J_g * k_g)])
    J_m = j_tot * (wz[0] * wz[1] / (wp[0] * wp[1])) ** 2
    J_g = J_l = (j_tot - J_m) / 2
    k_g, k_l = J_g * wz[0] ** 2, J_l * wz[1] ** 2
    return np.array([J_m, J_g, J_l, k_g, k_l, 0.04 * np.sqrt(J_g * k_g), 0.04 * np.sqrt(J_l * k_l)])


def peer(log, model):
    d = pd.read_csv(log, comment="#")
    u, y, fs = d["tau_m"].to_numpy(), d["acc_m"].to_numpy(), 1000.0
    f, p_uy = csd(u, y, fs, nperseg=8192)
    _, p_uu = welch(u, fs, nperseg=8192)
    band = (f >= 0.2) & (f <= 20.0)
    f, h = f[band], p_uy[band] / p_uu[band]
    mag = np.log(np.abs(h))
    pairs = 1 if model == "two_mass" else 2
    res = find_peaks(mag, prominence=0.5)[0][:pairs]
    anti = find_peaks(-mag, prominence=0.5)[0][:pairs]
    if len(res) < pairs or len(anti) < pairs:
        return None
    s, log_h = 2j * np.pi * f, np.log(h)

    def residuals(x):
        e = np.log(motor_frf(np.exp(x), s)) - log_h
        return np.concatenate([e.real, np.remainder(e.imag + np.pi, 2 * np.pi) - np.pi])

    return np.exp(least_squares(residuals, np.log(start(model, f, h, res, anti)), method="trf").x)


def main():
    binary = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build/benchmarks/batch_benchmark")
    out = subprocess.run([binary, "--benchmark_format=json"], check=True, capture_output=True,
                         text=True)
    bench = json.loads(out.stdout)["benchmarks"]
    unit = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
    ident = [b["real_time"] * unit[b["time_unit"]] for b in bench if b["name"].startswith("BM_Identify")]
    batch = {b["name"].split("/")[1]: b for b in bench if b["name"].startswith("BM_Batch")}
    rate = {j: batch[j]["items_per_s"] for j in ("1", "2")}

    logs = plain_logs()
    peer_s, solved = [], 0
    for log, model in logs:
        t0 = time.process_time()
        solved += peer(log, model) is not None
        peer_s.append(time.process_time() - t0)

    print(f"logs: {len(logs)} (the manifest rows without options); SciPy found the pairs on {solved}")
    print(f"frfkit identify, wall per log: median {np.median(ident):.3f} s, max {max(ident):.3f} s")
    print(f"SciPy loop, CPU per log:       median {np.median(peer_s):.3f} s, max {max(peer_s):.3f} s")
    print(f"SciPy / frfkit per log (median): {np.median(peer_s) / np.median(ident):.2f}x (target >= 50x)")
    print(f"frfkit batch: {rate['1']:.3f} items/s with --jobs 1, {rate['2']:.3f} with --jobs 2, "
          f"ratio {rate['2'] / rate['1']:.2f} (target >= 1.8)")
    print(f"SciPy loop per item / frfkit batch --jobs 1 per item: "
          f"{np.mean(peer_s) * rate['1']:.2f}x")


if __name__ == "__main__":
    main()
