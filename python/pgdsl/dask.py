"""Contingency screening on a Dask cluster (``dask.distributed``).

``screen(scenario, client, chunks=N)`` cuts the contingency list into ``N`` round-robin
shards — the shards of ``pgdsl screen --shard K/N`` —, computes each on a worker, and merges
them on the client exactly as ``pgdsl merge`` does (the same identity, digest and coverage
checks, then the rows against the scenario's contingency list). The result equals the
single-process screening's, its ``attrs["csv"]`` byte for byte.

The workers read the scenario and the files it names themselves, by its absolute path on the
client: every worker must see the files at that path (on a laptop's ``LocalCluster`` they do;
on Slurm or Kubernetes, a shared file system or an image with the data, see docs/python.md).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, List, Optional, Union

import pandas as pd

from . import Scenario, merge

__all__ = ["screen", "screen_shard"]


def screen_shard(
    scenario: str,
    k: int,
    n: int,
    lines: Optional[str] = None,
    tol: float = 1e-3,
    upper: float = 1.0,
    scan: int = 10,
    threads: Optional[int] = 1,
) -> str:
    """The JSON text of shard ``k`` of ``n`` (``shard-K-of-N.json``): the task each worker runs."""
    df = Scenario.load(scenario).screen(
        lines=lines, tol=tol, upper=upper, scan=scan, threads=threads, shard=(k, n), progress=False
    )
    return df.attrs["shard"]


def screen(
    scenario: Union[str, "os.PathLike[str]", Scenario],
    client: Any,
    chunks: Optional[int] = None,
    *,
    lines: Optional[str] = None,
    tol: float = 1e-3,
    upper: float = 1.0,
    scan: int = 10,
    threads_per_task: Optional[int] = 1,
) -> pd.DataFrame:
    """Screens ``scenario`` on the workers of ``client`` (a ``dask.distributed.Client``).

    ``chunks``: the number of shards (default: four per worker thread, so that a slow shard
    does not leave the others idle). ``threads_per_task``: the worker threads each shard uses
    (1: let Dask spread the shards over the cores). Returns the merged screening, as
    :func:`pgdsl.merge` does.
    """
    # Absolute, as the client sees it: a worker's working directory is its own. The merged
    # screening names the scenario by this path.
    path = os.path.abspath(os.fspath(scenario.source if isinstance(scenario, Scenario) else scenario))
    if chunks is None:
        chunks = 4 * max(1, sum(client.nthreads().values()))
    if chunks < 1:
        raise ValueError(f"chunks={chunks}: at least 1")
    futures = [
        client.submit(screen_shard, path, k, chunks, lines, tol, upper, scan, threads_per_task, pure=False)
        for k in range(1, chunks + 1)
    ]
    texts: List[str] = client.gather(futures)
    return merge(texts)
