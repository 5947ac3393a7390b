# SPDX-License-Identifier: GPL-3.0-or-later
"""frfkit: identify flexible robot drive trains from chirp experiments.

The same library as the ``frfkit`` command line, from Python: numpy arrays in, numpy arrays and
plain results out. Keyword options are the command line's flags with ``_`` for ``-`` and the
same defaults (docs/FORMATS.md §5): ``estimate(u, y, fs, estimator="h1", segment_samples=8192)``
is ``frfkit estimate --estimator h1 --segment-samples 8192``. Bad input raises
:class:`InputError` with the library's one-line message; a numerical failure (no pair in the
band, a fit that is not credible) is a status in the result, never an exception.

>>> import frfkit
>>> model = frfkit.identify("datasets/logs/thesis_fig_2_7_chirp_foh_40db.csv", model="two_mass")
>>> model.status, round(model.parameters["k_g"], 2)
('ok', 5.0)
"""

import json

from . import _frfkit
from ._frfkit import InputError

__version__ = _frfkit.__version__
__all__ = ["InputError", "Frf", "Model", "read_log", "estimate", "estimate_logs", "features",
           "match", "identify", "simulate", "validate", "read_model", "write_model",
           "__version__"]


def _flags(options):
    """The command-line arguments of keyword options: name=value → --name value; True → --name."""
    args = []
    for name, value in options.items():
        if value is None or value is False:
            continue
        flag = "--" + name.replace("_", "-")
        if value is True:
            args.append(flag)
        elif isinstance(value, (tuple, list)) and name == "band":
            args += [flag, "%r:%r" % (float(value[0]), float(value[1]))]
        elif isinstance(value, float):
            args += [flag, repr(value)]
        else:
            args += [flag, str(value)]
    return args


class Frf:
    """A frequency response: ``freq_hz``, complex ``G``, ``coherence``, ``std_re``, ``std_im``
    (numpy arrays, read-only views of the library's buffers; empty when not known) and
    ``metadata`` (dict). From :func:`estimate` also ``estimator``, ``hold``, ``sample_rate_hz``."""

    def __init__(self, data):
        self._data = data
        self.freq_hz = data["freq_hz"]
        self.G = data["G"]
        self.coherence = data["coherence"]
        self.std_re = data["std_re"]
        self.std_im = data["std_im"]
        self.metadata = dict(data["metadata"])
        self.estimator = data.get("estimator")
        self.hold = data.get("hold")
        self.sample_rate_hz = data.get("sample_rate_hz")

    def __len__(self):
        return len(self.freq_hz)

    def __repr__(self):
        return "Frf(%d lines, %s)" % (len(self), self.estimator or "given")


class Model:
    """A matched inverse model: ``status`` ('ok' or why not), ``message``, and for a model that
    would be written ``model`` ('two_mass' or 'three_mass'), ``parameters``, ``std`` (dicts in
    docs/FORMATS.md §4's names and order), ``covariance`` (numpy matrix in std's order),
    ``fit``, ``tracking`` and ``json`` (the model file's text, docs/FORMATS.md §4)."""

    def __init__(self, status, message, text):
        self.status = status
        self.message = message
        self.json = text
        document = json.loads(text) if text else {}
        self.document = document
        self.model = document.get("model")
        self.parameters = document.get("parameters", {})
        self.std = document.get("std", {})
        self.fit = document.get("fit", {})
        self.tracking = document.get("tracking", {})
        cov = document.get("covariance")
        self.covariance = None
        if cov is not None:
            import numpy
            self.covariance = numpy.array(cov["matrix"], dtype=float)

    def __repr__(self):
        return "Model(%s, %s)" % (self.status, self.model)


def _model(result):
    return Model(result["status"], result["message"], result["model_json"])


def read_log(path):
    """The columns of a time log (docs/FORMATS.md §1) as a dict of read-only numpy arrays, and
    its metadata: ``(columns, metadata)``."""
    d = _frfkit.read_log(str(path))
    return d["columns"], dict(d["metadata"])


def estimate(u, y, fs, reference=None, hold="zoh", input="tau_m", output="acc_m",
             metadata=None, **options):
    """The FRF y/u of one record sampled at ``fs`` Hz, as ``frfkit estimate`` estimates a log
    with columns ``input`` (u) and ``output`` (y; its name says the quantity: acc_m, vel_m,
    pos_m, or any name with ``output_quantity``) and ``ref`` (``reference``), under ``hold``,
    with the log's ``metadata`` (dict; e.g. the excitation's, as read_log gives it) if any.
    ``options``: the estimation flags (estimator, segment_samples, input_scale, …). Aligned
    float64 arrays with unit stride are read in place, without the GIL: do not write them from
    another thread meanwhile."""
    columns = {input: u, output: y}
    if reference is not None:
        columns["ref"] = reference
    meta = dict(metadata or {})
    meta.update({"sample_rate_hz": repr(float(fs)), "hold": hold})
    args = _flags(dict(options, input=input, output=output))
    return Frf(_frfkit.estimate_arrays(columns, list(meta.items()), args))


def estimate_logs(logs, **options):
    """The FRF of one or more logs of one experiment, as ``frfkit estimate LOG…``."""
    if isinstance(logs, str):
        logs = [logs]
    return Frf(_frfkit.estimate_logs([str(p) for p in logs], _flags(options)))


def _frf_dict(frf):
    if isinstance(frf, Frf):
        return frf._data
    return frf


def features(frf, band=None, min_coherence=0.5):
    """The resonance / anti-resonance pairs of an FRF (``frfkit features``): a dict with status,
    message, band_hz, dc_gain, hf_gain, collocated, anti_resonances, resonances (each a dict of
    omega_rad_s, freq_hz, zeta, evidence), warnings and rms_log_error."""
    lo, hi = band if band is not None else (0.0, 0.0)
    return _frfkit.features(_frf_dict(frf), float(lo), float(hi), float(min_coherence))


def match(frf, model="auto", strategy=None, method="ceres", **options):
    """A matched inverse model of an FRF (``frfkit match``): a :class:`Model`."""
    args = _flags(dict(options, model=model, strategy=strategy, method=method))
    return _model(_frfkit.match(_frf_dict(frf), args))


def identify(log, model="auto", strategy=None, method="ceres", **options):
    """Estimate, find the pairs and match a model from one log (``frfkit identify``): a
    :class:`Model` whose parameters equal the model file the command line writes."""
    args = _flags(dict(options, model=model, strategy=strategy, method=method))
    return _model(_frfkit.identify(str(log), args))


def read_model(path):
    """A model file (docs/FORMATS.md §4), checked by the library's reader: a :class:`Model`."""
    with open(path, encoding="utf-8") as f:
        text = f.read()
    _frfkit.check_model(text, str(path))
    document = json.loads(text)
    return Model(document.get("fit", {}).get("status", "ok"), "", text)


def write_model(model, path):
    """Writes a :class:`Model` (or a model file's dict) atomically, after the reader's checks."""
    text = model.json if isinstance(model, Model) else json.dumps(model, indent=2)
    _frfkit.write_model(text, str(path))


def _run(command, options):
    code, summary, human = _frfkit.run_command(command, _flags(options))
    result = json.loads(summary)
    result["exit_code"] = code
    result["human"] = human
    return result


def simulate(plant, out=None, **options):
    """A chirp experiment on a plant model file (``frfkit simulate --plant PLANT``), logged to
    ``out`` (docs/FORMATS.md §1), or to a temporary file when ``out`` is None. Returns
    ``(columns, metadata, summary)``: the log as read_log reads it, and the command's summary.
    ``options``: its flags (hold, noise_snr_db, seed, encoder_counts, excitation flags, …)."""
    import tempfile
    with tempfile.TemporaryDirectory() as folder:
        path = str(out) if out is not None else folder + "/log.csv"
        summary = _run("simulate", dict(options, plant=str(plant), output_file=path))
        if summary["exit_code"] != 0:
            return None, None, summary
        columns, metadata = read_log(path)
        return {k: v.copy() for k, v in columns.items()}, metadata, summary


def validate(plant, inverse=None, **options):
    """The closed-loop run of ``frfkit validate --plant PLANT --inverse INVERSE`` (None: none,
    PID only): its summary (docs/FORMATS.md §7) as a dict, with ``exit_code`` and ``result``,
    the validation file (docs/FORMATS.md §6). ``options``: its flags (trajectory,
    feedforward, compensation, kp, kv, ti, fs, uncertainty, seed, …)."""
    import tempfile
    with tempfile.TemporaryDirectory() as folder:
        path = folder + "/result.json"
        summary = _run("validate", dict(options, plant=str(plant), output_file=path,
                                        inverse="none" if inverse is None else str(inverse)))
        try:
            with open(path, encoding="utf-8") as f:
                summary["result"] = json.load(f)
        except FileNotFoundError:
            summary["result"] = None
        return summary

