#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The Python module's speed (issue 17), each figure beside its peer in the same run:

1. frfkit.estimate on a 1e7-sample in-memory record (H1, 8192-sample Hann segments, half
   overlap) against scipy.signal.csd + welch with the same settings, as a ratio;
2. 4 threads calling frfkit.identify at once against 1 thread (the GIL released: target >= 1.8x
   on 2 cores), over the bundled Fig 2.7 and Fig 2.10 logs;
3. frfkit.dask.run_batch on a 2-worker LocalCluster (processes) against `frfkit batch --jobs 2`
   on the bundled manifest, in items per second.

Usage: OMP_NUM_THREADS=1 PYTHONPATH=build /usr/bin/python3 benchmarks/compare_python.py [build/apps/frfkit]
"""

import os
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np
from scipy.signal import csd, lfilter, welch

import frfkit
import frfkit.dask

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CLI = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build", "apps", "frfkit")
LOGS = [os.path.join(ROOT, "datasets", "logs", name) for name in
        ("thesis_fig_2_7_chirp_foh_40db.csv", "thesis_fig_2_10_chirp_foh_40db.csv")]
MANIFEST = os.path.join(ROOT, "datasets", "manifest.csv")


def best_of(n, f):
    times = []
    for _ in range(n):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times)


def estimate_figures():
    rng = np.random.default_rng(1)
    fs, n, seg = 1000.0, 10_000_000, 8192
    u = rng.standard_normal(n)
    y = lfilter([0.05, 0.02], [1.0, -1.6, 0.7], u) + 0.01 * rng.standard_normal(n)
    ours = best_of(3, lambda: frfkit.estimate(u, y, fs, estimator="h1", segment_samples=seg))

    def peer():
        _, p_uy = csd(u, y, fs=fs, nperseg=seg, window="hann")
        _, p_uu = welch(u, fs=fs, nperseg=seg, window="hann")
        return p_uy / p_uu

    theirs = best_of(3, peer)
    print("estimate, 1e7 samples from numpy (H1, 8192-sample segments): frfkit %.3f s, "
          "scipy csd + welch %.3f s, ratio %.2fx" % (ours, theirs, theirs / ours))


def identify_figures():
    jobs = [LOGS[i % 2] for i in range(8)]

    def run(threads):
        queue = list(jobs)
        lock = threading.Lock()

        def worker():
            while True:
                with lock:
                    if not queue:
                        return
                    log = queue.pop()
                frfkit.identify(log)

        ts = [threading.Thread(target=worker) for _ in range(threads)]
        for t in ts:
            t.start()
        for t in ts:
            t.join()

    one = best_of(2, lambda: run(1))
    four = best_of(2, lambda: run(4))
    print("identify, 8 calls: 1 thread %.2f s, 4 threads %.2f s, ratio %.2fx (target >= 1.8)"
          % (one, four, one / four))


def batch_figures():
    from dask.distributed import Client, LocalCluster
    with tempfile.TemporaryDirectory() as folder:
        out = os.path.join(folder, "results.csv")
        cli = best_of(2, lambda: subprocess.run([CLI, "batch", MANIFEST, "--jobs", "2", "-o", out],
                                                capture_output=True, check=True))
        with open(out, encoding="utf-8") as f:
            rows = sum(1 for line in f if not line.startswith("#")) - 1  # less the column line
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        frfkit.dask.results_text(MANIFEST, client)  # workers warm
        dask = best_of(2, lambda: frfkit.dask.results_text(MANIFEST, client))
    items = frfkit._frfkit.manifest_rows(MANIFEST)
    print("batch of %d items (%d rows): frfkit batch --jobs 2 %.2f s (%.2f items/s), Dask "
          "2 workers %.2f s (%.2f items/s), ratio %.2f" % (items, rows, cli, items / cli, dask,
                                                         items / dask, cli / dask))


if __name__ == "__main__":
    estimate_figures()
    identify_figures()
    batch_figures()
