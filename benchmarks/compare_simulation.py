#!/usr/bin/python3
"""Simulation speed: frfkit's LtiPlant against SciPy on the same plants, in one run.

Runs build/benchmarks/plant_benchmark (Google Benchmark, JSON) and times SciPy's two ways of
simulating a sampled LTI system on the same exactly discretised plant (zoh, 1 kHz) and the same
number of samples: scipy.signal.dlsim (state space) and scipy.signal.lfilter (its transfer
function, SciPy's fastest path). Prints samples/s and the ratios.

Usage: /usr/bin/python3 benchmarks/compare_simulation.py [BUILD_DIR]
"""
import json
import subprocess
import sys
import time

import numpy as np
import scipy.linalg
import scipy.signal

build = sys.argv[1] if len(sys.argv) > 1 else "build"
FS = 1000.0
N = 200_000


def chain(inertias, stiffnesses, dampings):
    """docs/MATH.md §4: A = [0 I; -M^-1 K, -M^-1 D], B = [0; M^-1 e0], acc_m = row 0 of the lower half."""
    n = len(inertias)
    K = np.zeros((n, n))
    D = np.zeros((n, n))
    for i, (k, d) in enumerate(zip(stiffnesses, dampings), start=1):
        for M, v in ((K, k), (D, d)):
            M[i - 1, i - 1] += v
            M[i, i] += v
            M[i - 1, i] -= v
            M[i, i - 1] -= v
    Minv = np.diag(1.0 / np.asarray(inertias))
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ D]])
    B = np.concatenate([np.zeros(n), Minv[:, 0]])[:, None]
    C = A[n : n + 1, :]
    Dm = np.array([[1.0 / inertias[0]]])
    return A, B, C, Dm


def lumped_link(J_m, J_g, k_g, d_g, J_l, k_l, d_l, n):
    s = sum(j * j for j in range(1, n + 1))
    return chain([J_m, J_g] + [J_l * i * i / s for i in range(1, n + 1)],
                 [k_g] + [n * k_l] * n, [d_g] + [n * d_l] * n)


def best_of(f, repeats=3):
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return best


def scipy_rates(A, B, C, D):
    sysd = scipy.signal.cont2discrete((A, B, C, D), 1.0 / FS, method="zoh")
    Ad, Bd, Cd, Dd = sysd[:4]
    u = np.sin(2 * np.pi * np.linspace(0.0, 20.0, N) * np.linspace(0.0, 1.0, N))
    t = np.arange(N) / FS
    t_dlsim = best_of(lambda: scipy.signal.dlsim((Ad, Bd, Cd, Dd, 1.0 / FS), u, t=t))
    b, a = scipy.signal.ss2tf(Ad, Bd, Cd, Dd)
    t_lfilter = best_of(lambda: scipy.signal.lfilter(b[0], a, u))
    return N / t_dlsim, N / t_lfilter


def frfkit_rates():
    out = subprocess.run([f"{build}/benchmarks/plant_benchmark", "--benchmark_format=json",
                          "--benchmark_min_time=0.5"], check=True, capture_output=True, text=True)
    return {b["name"]: b["items_per_second"] for b in json.loads(out.stdout)["benchmarks"]}


ours = frfkit_rates()
plants = {
    "two_mass (Fig 2.7)": (chain([6e-3, 30e-3], [5.0], [30e-3]), "BM_TwoMassModalAccOnly"),
    "multi_mass, 15 elements": (lumped_link(6e-3, 30e-3, 65.0, 30e-3, 60e-3, 20.0, 30e-3, 15),
                                "BM_Lumped15ModalAccOnly"),
}
print(f"{'plant (acc_m, zoh, 1 kHz)':28s} {'frfkit':>10s} {'dlsim':>10s} {'lfilter':>10s}"
      f" {'vs dlsim':>9s} {'vs lfilter':>10s}")
for name, (sys_c, bench) in plants.items():
    dlsim, lfilter = scipy_rates(*sys_c)
    r = ours[bench]
    print(f"{name:28s} {r:10.3g} {dlsim:10.3g} {lfilter:10.3g} {r / dlsim:8.0f}x {r / lfilter:9.1f}x")
print("samples per second, one core; frfkit: LtiPlant::step on blocks of 4096 samples")
