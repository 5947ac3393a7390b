#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The bias and the calibration of identify's parameters over noise seeds (issue 15).

For seeds S0 … S1−1: `frfkit simulate` of a bundled plant (its default 60 s chirp) with the given
hold and output SNR, then `frfkit identify --model three_mass` (extra flags after the seeds go to
identify). Per parameter: the mean signed error with its standard error, the scatter, the mean
std, their ratio and the rms of z = error/std.

Usage: /usr/bin/python3 scripts/bias_over_seeds.py FRFKIT PLANT HOLD SNR_DB S0 S1 [identify flags]
e.g.   /usr/bin/python3 scripts/bias_over_seeds.py build/apps/frfkit thesis_fig_2_10 foh 40 0 120
"""

import json
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    cli, plant, hold, snr, s0, s1 = sys.argv[1:7]
    extra = sys.argv[7:]
    plant_file = os.path.join(ROOT, "datasets", "plants", plant + ".json")
    truth = json.load(open(plant_file))["parameters"]
    with tempfile.TemporaryDirectory() as tmp:
        def run(seed):
            log = os.path.join(tmp, "log_%d.csv" % seed)
            model = os.path.join(tmp, "model_%d.json" % seed)
            subprocess.run([cli, "simulate", "--plant", plant_file, "--hold", hold,
                            "--noise-snr-db", snr, "--seed", str(seed), "-o", log],
                           check=True, capture_output=True)
            r = subprocess.run([cli, "identify", log, "--model", "three_mass", "-o", model] + extra,
                               capture_output=True)
            if r.returncode != 0:
                return None
            m = json.load(open(model))
            return m["parameters"], dict(m.get("std", {}))

        with ThreadPoolExecutor(os.cpu_count()) as pool:
            results = [r for r in pool.map(run, range(int(s0), int(s1))) if r]
    print("%s %s %s dB: %d of %d seeds ok" % (plant, hold, snr, len(results), int(s1) - int(s0)))
    for name, value in truth.items():
        e = np.array([p[name] / value - 1.0 for p, _ in results])
        sd = np.array([s.get(name, np.nan) / value for _, s in results])
        se = e.std(ddof=1) / np.sqrt(len(e))
        print("%4s bias %+.4f %% ± %.4f (%+.1f SE)  scatter %.4f %%  std %.4f %%  std/scatter %.2f"
              "  rms z %.2f" % (name, 100 * e.mean(), 100 * se, e.mean() / se, 100 * e.std(ddof=1),
                                100 * sd.mean(), sd.mean() / e.std(ddof=1),
                                np.sqrt(np.mean((e / sd) ** 2))))


if __name__ == "__main__":
    main()
