#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The three-mass full-FRF fit (docs/MATH.md §8) of frfkit beside scipy.optimize.least_squares.

Runs match_benchmark's BM_CeresThreeMassFit with --benchmark_format=json, rebuilds its data
(Fig 2.10's exact FRF on 2000 log-spaced lines 0.1–20 Hz times 1 + 0.01 (sin 37k + j cos 53k)),
fits the same residuals (real and wrapped imaginary parts of log G_θ − log Ĝ, w = 1) in the same
variables (log θ) from the same start (the benchmark's counters), and prints both times, both
final costs (½ Σ r²) and the speed ratio (target ≥ 20× at equal or better cost).

Usage: /usr/bin/python3 benchmarks/compare_match.py [path/to/match_benchmark]
"""

import json
import subprocess
import sys
import time

import numpy as np
from scipy.optimize import least_squares

NAMES = ["J_m", "J_g", "J_l", "k_g", "k_l", "d_g", "d_l"]
LINES = 2000
TRUTH = [0.006, 0.030, 0.060, 5.0, 5.0, 0.030, 0.030]  # Fig 2.10 (docs/MATH.md §13)


def polynomials(p):
    """N and D of docs/MATH.md §3, highest power first (numpy.polyval order)."""
    J_m, J_g, J_l, k_g, k_l, d_g, d_l = p
    Jt = J_m + J_g + J_l
    n = [J_g * J_l, J_g * d_l + J_l * d_g + J_l * d_l,
         J_g * k_l + J_l * k_g + J_l * k_l + d_g * d_l, d_g * k_l + d_l * k_g, k_g * k_l]
    d = [J_m * J_g * J_l,
         J_g * J_l * d_g + J_m * J_g * d_l + J_m * J_l * d_g + J_m * J_l * d_l,
         J_g * J_l * k_g + J_m * J_g * k_l + J_m * J_l * k_g + J_m * J_l * k_l
         + Jt * d_g * d_l,
         Jt * (d_g * k_l + d_l * k_g), Jt * k_g * k_l]
    return n, d


def model(p, s):
    n, d = polynomials(p)
    return np.polyval(n, s) / np.polyval(d, s)


def data():
    k = np.arange(LINES)
    hz = 0.1 * 200.0 ** (k / (LINES - 1.0))
    s = 2j * np.pi * hz
    e = 0.01 * np.sin(37.0 * k) + 0.01j * np.cos(53.0 * k)
    return s, model(TRUTH, s) * (1.0 + e)


def residuals(x, s, log_g):
    e = np.log(model(np.exp(x), s)) - log_g
    return np.concatenate([e.real, np.remainder(e.imag + np.pi, 2 * np.pi) - np.pi])


def main():
    binary = sys.argv[1] if len(sys.argv) > 1 else "build-fit/benchmarks/match_benchmark"
    out = subprocess.run([binary, "--benchmark_filter=BM_CeresThreeMassFit$",
                          "--benchmark_format=json"], check=True, capture_output=True, text=True)
    bench = json.loads(out.stdout)["benchmarks"][0]
    unit = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[bench["time_unit"]]
    frfkit_cpu = bench["cpu_time"] * unit
    frfkit_wall = bench["real_time"] * unit
    frfkit_cost = bench["final_cost"]
    start = np.array([bench["start_" + n] for n in NAMES])
    # The fit's positive start for a damping of 0 (fit.hpp): ζ = 0.02, d = 2ζ √(J k).
    if start[5] <= 0:
        start[5] = 2 * 0.02 * np.sqrt(start[1] * start[3])
    if start[6] <= 0:
        start[6] = 2 * 0.02 * np.sqrt(start[2] * start[4])

    s, g = data()
    log_g = np.log(g)
    x0 = np.log(start)
    results = {}
    for method in ("lm", "trf"):
        best_cpu, best_wall, fit = np.inf, np.inf, None
        for _ in range(5):
            c0, w0 = time.process_time(), time.perf_counter()
            fit = least_squares(residuals, x0, args=(s, log_g), method=method,
                                xtol=1e-12, ftol=1e-12, gtol=1e-14)
            best_cpu = min(best_cpu, time.process_time() - c0)
            best_wall = min(best_wall, time.perf_counter() - w0)
        results[method] = (best_cpu, best_wall, fit)

    print(f"three_mass fit, {LINES} lines, start from the benchmark's closed form")
    print(f"{'':24s}{'cpu [ms]':>10s}{'wall [ms]':>11s}{'final cost':>16s}{'evals':>8s}")
    print(f"{'frfkit (Ceres)':24s}{frfkit_cpu * 1e3:10.3f}{frfkit_wall * 1e3:11.3f}"
          f"{frfkit_cost:16.9e}{int(bench['fit_iterations']):8d}  (LM iterations)")
    for method, (cpu, wall, fit) in results.items():
        print(f"{'scipy least_squares ' + method:24s}{cpu * 1e3:10.3f}{wall * 1e3:11.3f}"
              f"{fit.cost:16.9e}{fit.nfev:8d}  (residual evaluations)")
    ok = True
    for method, (cpu, _, fit) in results.items():
        ratio = cpu / frfkit_cpu
        equal_or_better = frfkit_cost <= fit.cost * (1 + 1e-9)
        ok = ok and ratio >= 20 and equal_or_better
        print(f"scipy {method} / frfkit (cpu): {ratio:.1f}x; frfkit cost "
              f"{'equal or better' if equal_or_better else 'WORSE'} "
              f"({frfkit_cost:.12g} vs {fit.cost:.12g})")
    print("target (>= 20x at equal or better cost):", "met" if ok else "NOT met")


if __name__ == "__main__":
    main()
