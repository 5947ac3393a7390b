# SPDX-License-Identifier: GPL-3.0-or-later
"""``frfkit batch`` on a Dask cluster: the items of a manifest mapped over a
``dask.distributed`` client, the same rows as the command line writes (docs/FORMATS.md §8),
failures included.

>>> from dask.distributed import Client, LocalCluster
>>> import frfkit.dask
>>> with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
...     rows = frfkit.dask.run_batch("datasets/manifest.csv", client, out="results.csv")

The same call runs on a Slurm cluster (``dask_jobqueue.SLURMCluster``) or on Kubernetes
(``dask_kubernetes``): only the cluster object changes. A worker that dies mid-batch loses no
item: the scheduler runs its items again on another worker (``retries``).
"""

import csv
import io
import os
import tempfile

from . import _frfkit


def _item(manifest, row):
    """The results lines of one manifest row (run on a worker; the GIL is released inside)."""
    return _frfkit.batch_item(manifest, row)


def results_text(manifest, client, retries=3):
    """The results file's text of ``frfkit batch MANIFEST`` (one shard), its items computed on
    ``client``'s workers, in manifest order."""
    manifest = os.path.abspath(manifest)
    rows = _frfkit.manifest_rows(manifest)
    futures = client.map(_item, [manifest] * rows, range(rows), pure=False, retries=retries)
    return _frfkit.batch_header(manifest) + "".join(client.gather(futures))


def run_batch(manifest, client, out=None, retries=3):
    """The result rows (dicts of the results columns, as text) of the manifest's items computed
    on ``client``; with ``out`` also the results file, written atomically."""
    text = results_text(manifest, client, retries)
    if out is not None:
        folder = os.path.dirname(os.path.abspath(out))
        with tempfile.NamedTemporaryFile("w", dir=folder, delete=False, encoding="utf-8") as f:
            f.write(text)
        os.replace(f.name, out)
    lines = [line for line in text.splitlines() if not line.startswith("#")]
    return list(csv.DictReader(io.StringIO("\n".join(lines) + "\n")))
