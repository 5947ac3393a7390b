#!/usr/bin/python3
"""Welch speed: frfkit's estimator against SciPy on the same 1e7 samples of two channels.

Runs BUILD_DIR/benchmarks/welch_benchmark (Google Benchmark, --benchmark_format=json) and times
what SciPy needs for the same H1 and coherence: scipy.signal.csd(u, y) plus scipy.signal.welch of
u and of y (Hann, nperseg 8192, 50 % overlap, detrend 'constant'), on the closed form the
benchmark generates. Prints the times and the ratios (SciPy / frfkit, frfkit / bare FFTW r2c).

Usage: /usr/bin/python3 benchmarks/compare_welch.py [BUILD_DIR]
"""
import json
import subprocess
import sys
import time

import numpy as np
import scipy.signal

build = sys.argv[1] if len(sys.argv) > 1 else "build"
N = 10_000_000
NPERSEG = 8192
FS = 1000.0
REPEATS = 3

# The same closed form as benchmarks/welch_benchmark.cpp.
k = np.arange(N, dtype=float)
p = k * 0.6180339887498949
p = p - np.floor(p) - 0.5
u = np.sin(0.01 * k + 1e-8 * k * k) + p
y = 0.5 * u + np.cos(0.37 * k)


def scipy_welch():
    kw = dict(fs=FS, window="hann", nperseg=NPERSEG, noverlap=NPERSEG // 2, detrend="constant")
    _, puy = scipy.signal.csd(u, y, **kw)
    _, puu = scipy.signal.welch(u, **kw)
    _, pyy = scipy.signal.welch(y, **kw)
    h1 = puy / puu
    coherence = np.abs(puy) ** 2 / (puu * pyy)
    return h1, coherence


best = float("inf")
for _ in range(REPEATS):
    t0 = time.perf_counter()
    scipy_welch()
    best = min(best, time.perf_counter() - t0)

out = subprocess.run(
    [f"{build}/benchmarks/welch_benchmark", "--benchmark_format=json",
     "--benchmark_repetitions=3", "--benchmark_report_aggregates_only=true"],
    check=True, capture_output=True, text=True).stdout
runs = json.loads(out)["benchmarks"]


def median_seconds(name):
    for r in runs:
        if r["run_name"].split("/")[0] == name and r.get("aggregate_name") == "median":
            scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[r["time_unit"]]
            return r["real_time"] * scale
    raise SystemExit(f"no median for {name} in the benchmark output")


ours = median_seconds("BM_WelchEstimatorH1")
bare = median_seconds("BM_BareFftwR2c")
bare_measured = median_seconds("BM_BareFftwR2cMeasured")
print(f"samples per channel       {N}")
print(f"scipy csd + 2 welch       {best * 1e3:9.1f} ms (best of {REPEATS})")
print(f"frfkit estimator (H1)     {ours * 1e3:9.1f} ms (median)")
print(f"bare FFTW r2c, same count {bare * 1e3:9.1f} ms (median; FFTW_ESTIMATE, the estimator's plan)")
print(f"  with an FFTW_MEASURE plan {bare_measured * 1e3:7.1f} ms (median)")
print(f"scipy / frfkit            {best / ours:9.2f}")
print(f"frfkit / bare r2c         {ours / bare:9.2f} (target <= 1.5)")
print(f"frfkit / bare, measured   {ours / bare_measured:9.2f}")
