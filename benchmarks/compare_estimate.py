#!/usr/bin/python3
"""`estimate` end to end (CSV in, FRF out): frfkit against pandas + SciPy on one 1e7-row log.

Runs BUILD_DIR/benchmarks/estimate_benchmark (Google Benchmark, --benchmark_format=json, 3
repetitions) with FRFKIT_ESTIMATE_LOG pointing into a temporary folder, so that the benchmark
writes the log there (docs/FORMATS.md §1: t, tau_m, acc_m at 1 kHz, the closed form of
compare_welch.py) and everything below reads that same file. Then, in the same run, times
(median of 3, wall time):

- pandas + SciPy: pandas.read_csv, scipy.signal.csd(u, y) and scipy.signal.welch(u) (Hann,
  nperseg 8192, 50 % overlap, detrend 'constant'), H1 = Puy / Puu on the lines inside (0, fs/2),
  and the FRF (freq_hz, re, im, mag_db, phase_deg) written with DataFrame.to_csv; also the same
  with scipy.signal.welch(y) and the coherence column, which frfkit's FRF file carries;
- the CLI itself, `frfkit estimate LOG --segment-samples 8192 -o FRF.csv`, as a subprocess.

Prints the times and the ratios (pandas + SciPy / frfkit), and checks that the CLI's FRF agrees
with SciPy's H1.

Usage: /usr/bin/python3 benchmarks/compare_estimate.py [BUILD_DIR]
"""
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
import pandas as pd
import scipy.signal

build = sys.argv[1] if len(sys.argv) > 1 else "build"
NPERSEG = 8192
REPEATS = 3

tmp = tempfile.mkdtemp(prefix="frfkit-compare-estimate-")
log = os.path.join(tmp, "log.csv")


def median_seconds(runs, name):
    for r in runs:
        if r["name"].startswith(name) and r.get("aggregate_name") == "median":
            scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[r["time_unit"]]
            return r["real_time"] * scale
    raise SystemExit(f"no median for {name} in the benchmark output")


def pandas_scipy(out, coherence):
    df = pd.read_csv(log, comment="#")
    t = df["t"].to_numpy()
    u = df["tau_m"].to_numpy()
    y = df["acc_m"].to_numpy()
    fs = (len(t) - 1) / (t[-1] - t[0])
    kw = dict(fs=fs, window="hann", nperseg=NPERSEG, noverlap=NPERSEG // 2, detrend="constant")
    f, puy = scipy.signal.csd(u, y, **kw)
    _, puu = scipy.signal.welch(u, **kw)
    inside = slice(1, -1)  # strictly inside (0, fs/2), as frfkit
    h = puy[inside] / puu[inside]
    cols = {"freq_hz": f[inside], "re": h.real, "im": h.imag,
            "mag_db": 20 * np.log10(np.abs(h)), "phase_deg": np.angle(h, deg=True)}
    if coherence:
        _, pyy = scipy.signal.welch(y, **kw)
        cols["coherence"] = np.abs(puy[inside]) ** 2 / (puu[inside] * pyy[inside])
    pd.DataFrame(cols).to_csv(out, index=False)
    return f[inside], h


def median_wall(fn):
    times = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), result


try:
    bench = subprocess.run(
        [f"{build}/benchmarks/estimate_benchmark", "--benchmark_format=json",
         f"--benchmark_repetitions={REPEATS}", "--benchmark_report_aggregates_only=true"],
        check=True, capture_output=True, text=True, env={**os.environ, "FRFKIT_ESTIMATE_LOG": log})
    runs = json.loads(bench.stdout)["benchmarks"]
    ours = median_seconds(runs, "BM_EstimateEndToEnd")
    read = median_seconds(runs, "BM_ReadLog")
    plan = median_seconds(runs, "BM_PlanFftw")
    est = median_seconds(runs, "BM_EstimateInMemory")
    write = median_seconds(runs, "BM_WriteFrf")

    scipy_frf = os.path.join(tmp, "frf_scipy.csv")
    theirs, (f_ref, h_ref) = median_wall(lambda: pandas_scipy(scipy_frf, coherence=False))
    theirs_coh, _ = median_wall(lambda: pandas_scipy(scipy_frf, coherence=True))
    t0 = time.perf_counter()
    pd.read_csv(log, comment="#")
    read_csv = time.perf_counter() - t0

    cli_frf = os.path.join(tmp, "frf_cli.csv")
    cli, _ = median_wall(lambda: subprocess.run(
        [f"{build}/apps/frfkit", "estimate", log, "--segment-samples", str(NPERSEG),
         "-o", cli_frf], check=True, capture_output=True))

    ours_frf = pd.read_csv(cli_frf, comment="#")
    if not np.allclose(ours_frf["freq_hz"], f_ref, rtol=1e-12, atol=0):
        raise SystemExit("frfkit and SciPy give different lines")
    g = ours_frf["re"].to_numpy() + 1j * ours_frf["im"].to_numpy()
    worst = np.max(np.abs(g - h_ref) / np.abs(h_ref))

    print(f"log                                {os.path.getsize(log) / 1e6:9.1f} MB, "
          f"{len(f_ref)} lines out")
    print(f"frfkit end to end (library)        {ours * 1e3:9.1f} ms (median of {REPEATS})")
    print(f"  read_log                         {read * 1e3:9.1f} ms")
    print(f"  FFTW plan (FFTW_ESTIMATE)        {plan * 1e3:9.1f} ms")
    print(f"  estimate (in memory)             {est * 1e3:9.1f} ms")
    print(f"  write_frf                        {write * 1e3:9.1f} ms")
    print(f"frfkit estimate CLI (subprocess)   {cli * 1e3:9.1f} ms (median of {REPEATS})")
    print(f"pandas + scipy csd + welch(u)      {theirs * 1e3:9.1f} ms (median of {REPEATS})")
    print(f"  of which pandas.read_csv         {read_csv * 1e3:9.1f} ms (one run)")
    print(f"pandas + scipy, with coherence     {theirs_coh * 1e3:9.1f} ms (median of {REPEATS})")
    print(f"pandas+scipy / frfkit library      {theirs / ours:9.2f} (target >= 5)")
    print(f"pandas+scipy / frfkit CLI          {theirs / cli:9.2f}")
    print(f"max |G_frfkit - G_scipy| / |G|     {worst:9.2e}")
finally:
    shutil.rmtree(tmp, ignore_errors=True)
