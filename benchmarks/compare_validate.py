#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The closed-loop validation run of frfkit (docs/MATH.md §9, §11) beside the same loop in numpy.

Runs validate_benchmark's BM_ValidateThreeMassExact/6 with --benchmark_format=json, then the
same 6 s run in numpy + scipy.linalg.expm: the thesis's 7-window move (docs/MATH.md §10, the
subset-sum formula), the exact three-mass inverse of Fig 2.10 (docs/MATH.md §9; its two lags
propagated on the half-sample grid, exact for the Taylor
polynomial of the reference up to q⁽⁶⁾ at each point), the 1 kHz P–PI servo
(k_p, k_v, T_i) = (0.75, 1.5, 0.25) with the feed-forward torque taken at mid-interval, and
the physical three-mass chain discretised with a zoh. Prints both steps per second, both
maximum errors and the speed ratio (target: frfkit >= 1e6 steps/s).

Usage: /usr/bin/python3 benchmarks/compare_validate.py [path/to/validate_benchmark]
"""

import itertools
import json
import math
import subprocess
import sys
import time

import numpy as np
from scipy.linalg import expm

J_m, J_g, J_l, k_g, k_l, d_g, d_l = 6e-3, 30e-3, 60e-3, 5.0, 5.0, 30e-3, 30e-3  # Fig 2.10
WINDOWS = [1.0, 0.2, 0.1, 0.05, 0.05, 0.05, 0.05]  # docs/MATH.md §10, q0 = 0, q1 = 1
K_P, K_V, T_I = 0.75, 1.5, 0.25
T = 1e-3
DURATION = 6.0


def trajectory(t):
    """q, q', ..., q'''' at t (docs/MATH.md §10: Σ_S (−1)^|S| (t − T_S)_+^(n−k) / (n−k)!)."""
    n = len(WINDOWS)
    scale = 1.0 / np.prod(WINDOWS)
    tc = np.minimum(t, sum(WINDOWS))
    out = np.zeros((7, t.size))
    for subset in itertools.product((0, 1), repeat=n):
        shift = sum(w for w, s in zip(WINDOWS, subset) if s)
        sign = -1.0 if sum(subset) % 2 else 1.0
        r = np.maximum(tc - shift, 0.0)
        for k in range(7):
            out[k] += sign * r ** (n - k) / math.factorial(n - k)
    out *= scale
    out[1:, t >= sum(WINDOWS)] = 0.0
    out[0, t >= sum(WINDOWS)] = 1.0
    return out


def feedforward(t):
    """φ_m, φ̇_m, τ of docs/MATH.md §9's three-mass inverse on the grid t (step h)."""
    h = t[1] - t[0]
    q = trajectory(t)
    a_l = k_l / d_l
    # z = (g, v): ġ = −a_l g + J_l/d_l q̈, v̇ = (J_g(q̈ + g̈) + J_l q̈ − k_g v)/d_g with
    # g̈ = a_l² g − a_l J_l/d_l q̈ + J_l/d_l q⁽³⁾; input w = (q̈, q⁽³⁾).
    A = np.array([[-a_l, 0.0], [J_g * a_l**2 / d_g, -k_g / d_g]])
    B = np.array([[J_l / d_l, 0.0],
                  [(J_g + J_l - J_g * a_l * J_l / d_l) / d_g, J_g * J_l / (d_l * d_g)]])
    # Exact over a step for a Taylor input: augment (q̈, q⁽³⁾, …, q⁽⁶⁾) as a chain of integrators
    # restarted from the analytic values at every grid point (q⁽⁷⁾ is piecewise constant).
    M = np.zeros((7, 7))
    M[:2, :2], M[:2, 2:4] = A, B
    M[2:6, 3:7] = np.eye(4)
    E = expm(M * h)
    Phi, G = E[:2, :2], E[:2, 2:]
    w = q[2:7]
    z = np.zeros((2, t.size))
    for k in range(t.size - 1):
        z[:, k + 1] = Phi @ z[:, k] + G @ w[:, k]
    g, v = z
    c = J_l / d_l
    g1 = -a_l * g + c * q[2]
    g2 = -a_l * g1 + c * q[3]
    g3 = -a_l * g2 + c * q[4]
    acc_g = q[2] + g2
    v1 = (J_g * acc_g + J_l * q[2] - k_g * v) / d_g
    v2 = (J_g * (q[3] + g3) + J_l * q[3] - k_g * v1) / d_g
    acc_m = q[2] + g2 + v2
    return q[0] + g + v, q[1] + g1 + v1, J_m * acc_m + J_g * acc_g + J_l * q[2]


def plant():
    """Physical three-mass chain (docs/MATH.md §3), x = (φ, φ̇), zoh at T."""
    Mi = np.diag([1 / J_m, 1 / J_g, 1 / J_l])
    K = np.array([[k_g, -k_g, 0], [-k_g, k_g + k_l, -k_l], [0, -k_l, k_l]])
    D = np.array([[d_g, -d_g, 0], [-d_g, d_g + d_l, -d_l], [0, -d_l, d_l]])
    A = np.block([[np.zeros((3, 3)), np.eye(3)], [-Mi @ K, -Mi @ D]])
    B = np.concatenate([np.zeros(3), Mi[:, 0]])
    M = np.zeros((7, 7))
    M[:6, :6], M[:6, 6] = A * T, B * T
    E = expm(M)
    return A, B, E[:6, :6], E[:6, 6]


def run():
    steps = int(round(DURATION / T))
    A, B, Phi, Gam = plant()
    grid = 0.5 * T * np.arange(2 * steps)
    pos_ref, vel_ref, tau = feedforward(grid)
    q = trajectory(T * np.arange(steps))
    x = np.zeros(6)
    integral = 0.0
    worst = np.zeros(2)
    for k in range(steps):
        e_v = K_P * (pos_ref[2 * k] - x[0]) + vel_ref[2 * k] - x[3]
        integral += T * e_v
        u = tau[2 * k + 1] + K_V * (e_v + integral / T_I)
        worst = np.maximum(worst, np.abs([q[0, k] - x[2], q[1, k] - x[5]]))
        x = Phi @ x + Gam * u
    return steps, worst


def main():
    binary = sys.argv[1] if len(sys.argv) > 1 else "build-ff/benchmarks/validate_benchmark"
    out = subprocess.run([binary, "--benchmark_filter=BM_ValidateThreeMassExact/6$",
                          "--benchmark_format=json"], check=True, capture_output=True, text=True)
    bench = json.loads(out.stdout)["benchmarks"][0]
    frfkit_rate = bench["items_per_second"]

    start = time.process_time()
    steps, worst = run()
    numpy_cpu = time.process_time() - start
    numpy_rate = steps / numpy_cpu

    print(f"three_mass exact inverse on Fig 2.10, 1 kHz servo, {steps} steps (6 s)")
    print(f"{'':10s}{'steps/s':>14s}{'max angle [rad]':>18s}{'max speed [rad/s]':>20s}")
    print(f"{'frfkit':10s}{frfkit_rate:14.4g}{bench['max_angle_error_rad']:18.4g}"
          f"{bench['max_speed_error_rad_s']:20.4g}")
    print(f"{'numpy':10s}{numpy_rate:14.4g}{worst[0]:18.4g}{worst[1]:20.4g}")
    print(f"frfkit / numpy (cpu): {frfkit_rate / numpy_rate:.0f}x")
    print("target (frfkit >= 1e6 steps/s):", "met" if frfkit_rate >= 1e6 else "NOT met")


if __name__ == "__main__":
    main()
