"""Maps over μ × a second parameter, serial or on Dask."""

from __future__ import annotations

import json
import os
import tempfile
import time
from typing import Any, Callable, Iterable, List, Optional, Tuple, Union

from . import _squeal
from .model import Model
from .results import Map
from .settings import grid, solver_settings


def _request(mu, parameter, values, out, resume, shard, settings) -> dict:
    return {
        "mu": grid("mu", mu),
        "parameter": "load_scale" if parameter == "load_scale" else {"field": parameter.replace("__", ".")},
        "values": grid("values", values),
        "settings": solver_settings(**settings),
        "out": os.fspath(out),
        "resume": bool(resume),
        "shard": None if shard is None else {"index": int(shard[0]), "count": int(shard[1])},
    }


# The Dask event topic a worker's progress lines are sent to.
PROGRESS_TOPIC = "squeal-map-progress"


def _column(model: Model, request: str, column: int, forward: bool = False) -> List[Tuple[str, bytes]]:
    """A Dask task: solves one column and returns its point files, so that
    the client has them even when the workers do not share its disk. With
    ``forward``, each progress line goes to the client as a Dask event."""
    out = json.loads(request)["out"]
    hear = None
    if forward:
        from dask.distributed import get_worker

        worker = get_worker()

        def hear(line: str) -> None:
            worker.log_event(PROGRESS_TOPIC, line)

    points = json.loads(_squeal.map_column(model._h, request, column, hear))
    files = []
    for pt in points:
        name = f"{column:03}-{pt['point']['index']:03}.json"
        with open(os.path.join(out, "points", name), "rb") as f:
            files.append((name, f.read()))
    return files


def _keep(out: str, files: List[Tuple[str, bytes]]) -> None:
    """Writes point files a worker returned (atomically) where they differ."""
    folder = os.path.join(out, "points")
    os.makedirs(folder, exist_ok=True)
    for name, data in files:
        path = os.path.join(folder, name)
        if os.path.exists(path):
            with open(path, "rb") as f:
                if f.read() == data:
                    continue
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{name}.")
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)


def _client(client: Any):
    """A dask.distributed client: the one given, one connected to an
    address, or one on a new two-worker LocalCluster (``"local"``)."""
    from dask.distributed import Client, LocalCluster

    if isinstance(client, str) and client != "local":
        return Client(client), None
    if client is True or client == "local":
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
        return Client(cluster), cluster
    return client, None


def map(
    model: Model,
    mu: Iterable[float],
    parameter: str,
    values: Iterable[float],
    *,
    out: Union[str, os.PathLike],
    client: Any = None,
    resume: bool = False,
    shard: Optional[Tuple[int, int]] = None,
    progress: Optional[Callable[[str], Any]] = None,
    **settings: Any,
) -> Map:
    """The steady state over ``mu`` × ``parameter`` (``squeal map``).

    ``parameter`` is ``"load_scale"`` (every static load times the value)
    or a field of the model's built-in source (a brake case field such as
    ``"pad.thickness"``, a Hoffmann parameter). Each column — one value —
    is a sweep along μ by continuation; every point is written to
    ``out/points`` as it is solved, and ``map.json``, ``map.csv`` and
    ``map.png`` gather them.

    ``client`` sends the columns to Dask workers: a
    ``dask.distributed.Client``, a scheduler address, or ``"local"`` for a
    two-worker ``LocalCluster``. The result and the files are the same as
    the serial run's. ``shard=(i, n)`` solves the i-th of n parts of the
    columns (a batch scheduler's array job; gather with ``resume=True``).
    ``progress`` receives every progress line, on Dask as the workers send
    them (as Dask events, in the order they reach the client).
    Solver settings are keywords, as for :meth:`Model.solve`.
    """
    req = _request(mu, parameter, values, out, resume, shard, settings)
    text = json.dumps(req)
    if client is None:
        return Map(_squeal.map_run(model._h, text, progress))
    start = time.perf_counter()
    os.makedirs(os.path.join(req["out"], "points"), exist_ok=True)
    dask_client, cluster = _client(client)
    try:
        n = len(req["values"])
        columns = range(n) if shard is None else range((shard[0] - 1) * n // shard[1], shard[0] * n // shard[1])
        if progress is not None:
            dask_client.subscribe_topic(PROGRESS_TOPIC, lambda event: progress(event[1]))
        remote = dask_client.scatter(model, broadcast=True)
        futures = [dask_client.submit(_column, remote, text, c, progress is not None, pure=False) for c in columns]
        for files in dask_client.gather(futures):
            _keep(req["out"], files)
    finally:
        if progress is not None:
            dask_client.unsubscribe_topic(PROGRESS_TOPIC)
        if cluster is not None:
            dask_client.close()
            cluster.close()
    return Map(_squeal.map_gather(model.source, text, time.perf_counter() - start))
