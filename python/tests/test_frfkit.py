# SPDX-License-Identifier: GPL-3.0-or-later
"""The Python module against the command line on the bundled data: the same numbers to the bit
(model files written with round-trip digits), the same errors, statuses as statuses, threads that
run at once, and the Dask batch equal to `frfkit batch`, also when a worker dies mid-batch.

Run by ctest (python/CMakeLists.txt) with PYTHONPATH at the build tree, FRFKIT_CLI the built
command line and FRFKIT_ROOT the source tree."""

import csv
import io
import json
import os
import subprocess
import threading

import numpy as np
import pytest

import frfkit

ROOT = os.environ.get("FRFKIT_ROOT", os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("FRFKIT_CLI", "frfkit")
LOGS = os.path.join(ROOT, "datasets", "logs")
FIG_2_7 = os.path.join(LOGS, "thesis_fig_2_7_chirp_foh_40db.csv")
FIG_2_10 = os.path.join(LOGS, "thesis_fig_2_10_chirp_foh_40db.csv")
DRIVE = os.path.join(LOGS, "thesis_fig_2_7_chirp_zoh_drive_logger.csv")
DRIVE_OPTIONS = {"time": "time", "input": "iq", "input_scale": 0.5, "output": "enc",
                 "output_quantity": "position", "output_scale": 1.5339807878856412e-03}


def cli(*args):
    return subprocess.run([CLI, *args], capture_output=True, text=True, check=False)


def cli_flags(options):
    return frfkit._flags(options)


def test_version_is_the_command_lines():
    assert cli("--version").stdout.split()[-1] == frfkit.__version__


@pytest.mark.parametrize("log,options", [
    (FIG_2_7, {"model": "two_mass"}),
    (FIG_2_10, {}),
    (DRIVE, dict(DRIVE_OPTIONS, model="two_mass")),
])
def test_identify_equals_the_command_line(tmp_path, log, options):
    out = tmp_path / "m.json"
    run = cli("identify", log, *cli_flags(options), "-o", str(out))
    assert run.returncode == 0, run.stderr
    written = json.loads(out.read_text())
    model = frfkit.identify(log, **options)
    assert model.status == "ok"
    assert model.model == written["model"]
    assert model.parameters == written["parameters"]
    assert model.std == written["std"]
    np.testing.assert_array_equal(model.covariance, np.array(written["covariance"]["matrix"]))
    assert model.document["tracking"] == written["tracking"]


def read_frf_file(path):
    with open(path, encoding="utf-8") as f:
        lines = [line for line in f if not line.startswith("#")]
    rows = list(csv.DictReader(io.StringIO("".join(lines))))
    freq = np.array([float(r["freq_hz"]) for r in rows])
    g = np.array([complex(float(r["re"]), float(r["im"])) for r in rows])
    return freq, g


def test_estimate_of_arrays_equals_the_command_line_on_the_log(tmp_path):
    out = tmp_path / "g.frf"
    assert cli("estimate", FIG_2_10, "-o", str(out)).returncode == 0
    freq, g = read_frf_file(out)
    columns, metadata = frfkit.read_log(FIG_2_10)
    fs = float(metadata["sample_rate_hz"])
    frf = frfkit.estimate(columns["tau_m"], columns["acc_m"], fs, hold=metadata["hold"],
                          metadata=metadata)
    assert frf.estimator == "lpm"
    np.testing.assert_array_equal(frf.freq_hz, freq)
    np.testing.assert_array_equal(frf.G, g)
    assert not frf.G.flags.writeable  # a view of the library's buffer


def test_estimate_reads_any_layout_and_dtype_as_float64():
    # float64 with unit stride is read in place; a strided or float32 array is converted once,
    # to the same samples (float32 rounded), so the same FRF.
    columns, metadata = frfkit.read_log(FIG_2_7)
    fs = float(metadata["sample_rate_hz"])
    u, y = columns["tau_m"], columns["acc_m"]
    options = dict(hold=metadata["hold"], metadata=metadata, estimator="h1")
    base = frfkit.estimate(u, y, fs, **options)
    doubled = np.repeat(u, 2)[::2]  # a strided view of the same values
    assert not doubled.flags.c_contiguous
    np.testing.assert_array_equal(frfkit.estimate(doubled, y, fs, **options).G, base.G)
    single = frfkit.estimate(u.astype(np.float32).astype(np.float64), y, fs, **options)
    np.testing.assert_array_equal(frfkit.estimate(u.astype(np.float32), y, fs, **options).G,
                                  single.G)
    misaligned = np.frombuffer(bytearray(8 * u.size + 3), dtype=np.float64, offset=3,
                               count=u.size)
    assert misaligned.ctypes.data % 8 != 0
    np.copyto(misaligned, u)
    np.testing.assert_array_equal(frfkit.estimate(misaligned, y, fs, **options).G, base.G)
    with pytest.raises(frfkit.InputError, match="samples"):
        frfkit.estimate(u[:-1], y, fs, **options)


def test_features_and_match_equal_the_command_line(tmp_path):
    frf_file = tmp_path / "g.frf"
    assert cli("estimate", FIG_2_7, "-o", str(frf_file)).returncode == 0
    features_file = tmp_path / "f.json"
    assert cli("features", str(frf_file), "-o", str(features_file)).returncode == 0
    written = json.loads(features_file.read_text())
    frf = frfkit.estimate_logs(FIG_2_7)
    found = frfkit.features(frf)
    assert found["status"] == "ok"
    for kind in ("anti_resonances", "resonances"):
        assert [s["freq_hz"] for s in found[kind]] == [s["freq_hz"] for s in written[kind]]
        assert [s["zeta"] for s in found[kind]] == [s["zeta"] for s in written[kind]]
    model_file = tmp_path / "m.json"
    assert cli("match", str(frf_file), "--model", "two_mass", "-o", str(model_file)).returncode == 0
    assert frfkit.match(frf, model="two_mass").parameters == \
        json.loads(model_file.read_text())["parameters"]


def test_bad_input_is_an_input_error_with_the_command_lines_message(tmp_path):
    missing = str(tmp_path / "missing.csv")
    run = cli("identify", missing, "-o", str(tmp_path / "m.json"))
    with pytest.raises(frfkit.InputError) as error:
        frfkit.identify(missing)
    assert str(error.value) in run.stderr
    with pytest.raises(frfkit.InputError, match="--segment-samples"):
        frfkit.identify(FIG_2_7, estimator="h1", segment_samples=1)
    with pytest.raises(frfkit.InputError, match="bogus"):
        frfkit.identify(FIG_2_7, bogus=3)
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "frfkit.model/1", "model": "two_mass", '
                   '"parameters": {"J_m": 0.006, "J_g": 0.03, "k_g": -5, "d_g": 0.03}}')
    with pytest.raises(frfkit.InputError, match="k_g"):
        frfkit.read_model(bad)


def test_a_numerical_failure_is_a_status():
    # Two resonances are needed for a three-mass model; Fig 2.7's log has one.
    model = frfkit.identify(FIG_2_7, model="three_mass")
    assert model.status != "ok"
    assert model.message
    assert model.parameters == {}


def test_read_and_write_model_round_trip(tmp_path):
    model = frfkit.identify(FIG_2_7, model="two_mass")
    path = tmp_path / "m.json"
    frfkit.write_model(model, path)
    again = frfkit.read_model(path)
    assert again.parameters == model.parameters
    assert again.std == model.std


def test_threads_give_the_same_models():
    models = [None] * 4

    def work(i):
        models[i] = frfkit.identify(FIG_2_7 if i % 2 else FIG_2_10)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    alone = {FIG_2_7: frfkit.identify(FIG_2_7), FIG_2_10: frfkit.identify(FIG_2_10)}
    for i, m in enumerate(models):
        assert m.parameters == alone[FIG_2_7 if i % 2 else FIG_2_10].parameters


def rows_without_seconds(text):
    lines = [line for line in text.splitlines() if not line.startswith("#")]
    rows = list(csv.DictReader(io.StringIO("\n".join(lines) + "\n")))
    for r in rows:
        del r["seconds"]
    return rows


@pytest.fixture(scope="module")
def cli_batch(tmp_path_factory):
    out = tmp_path_factory.mktemp("batch") / "results.csv"
    run = cli("batch", os.path.join(ROOT, "datasets", "manifest.csv"), "-o", str(out))
    assert run.returncode == 0, run.stderr
    return out.read_text()


def test_dask_batch_equals_the_command_line(cli_batch, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    import frfkit.dask
    out = tmp_path / "dask.csv"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        rows = frfkit.dask.run_batch(os.path.join(ROOT, "datasets", "manifest.csv"), client,
                                     out=str(out))
    assert len(rows) == 28
    assert rows_without_seconds(out.read_text()) == rows_without_seconds(cli_batch)
    header = [line for line in out.read_text().splitlines() if line.startswith("#")]
    assert header == [line for line in cli_batch.splitlines() if line.startswith("#")]


def test_a_worker_killed_mid_batch_loses_no_item(cli_batch):
    distributed = pytest.importorskip("dask.distributed")
    import frfkit.dask
    manifest = os.path.join(ROOT, "datasets", "manifest.csv")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        worker = next(iter(client.scheduler_info()["workers"]))
        # The worker's process ends 1 s into the batch, with items running; its nanny starts a
        # new one and the scheduler runs the lost items again.
        client.run(lambda: threading.Timer(1.0, os._exit, [1]).start(), workers=[worker])
        text = frfkit.dask.results_text(manifest, client)
    assert rows_without_seconds(text) == rows_without_seconds(cli_batch)


def test_simulate_and_validate_equal_the_command_line(tmp_path):
    plant = os.path.join(ROOT, "datasets", "plants", "thesis_fig_2_7.json")
    log = tmp_path / "log.csv"
    assert cli("simulate", "--plant", plant, "--hold", "zoh", "--noise-snr-db", "40", "--seed",
               "3", "-o", str(log)).returncode == 0
    columns, metadata, summary = frfkit.simulate(plant, hold="zoh", noise_snr_db=40, seed=3)
    assert summary["exit_code"] == 0
    written, written_meta = frfkit.read_log(log)
    assert sorted(columns) == sorted(written)
    for name in written:
        np.testing.assert_array_equal(columns[name], written[name])
    assert metadata == written_meta
    result = tmp_path / "v.json"
    assert cli("validate", "--plant", plant, "--inverse", plant, "-o", str(result)).returncode == 0
    run = frfkit.validate(plant, plant)
    assert run["exit_code"] == 0
    assert run["result"] == json.loads(result.read_text())
    with pytest.raises(frfkit.InputError, match="--kp"):
        frfkit.validate(plant, plant, kp=-1)
