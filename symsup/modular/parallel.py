"""Running the module tasks: in this process, or as tasks on a Dask ``distributed`` cluster.

``distributed`` is imported only when a cluster is used; without it, sequential execution still works.  A
``LocalCluster`` started here has one single-threaded worker process per core (so each task builds its own BDD
manager in its own process) and listens on the loopback interface only (its dashboard on a free port);
``scheduler`` names an existing one.
"""
from __future__ import annotations

import importlib
import os
from collections.abc import Callable, Sequence
from typing import Any, TypeVar

from symsup.errors import InputError

T = TypeVar("T")
R = TypeVar("R")


def _distributed() -> Any:
    """The ``distributed`` module (by name: it is an optional dependency, absent from the type check too)."""
    try:
        return importlib.import_module("distributed")
    except ImportError:
        raise InputError("parallel modular synthesis needs Dask's 'distributed' package "
                         "(pip install distributed); or run it sequentially (parallel=False)") from None


def run_tasks(fn: Callable[[T], R], items: Sequence[T], scheduler: str | None = None, workers: int | None = None,
              parallel: bool = True) -> list[R]:
    """``[fn(x) for x in items]``, in order: sequentially when ``parallel`` is False, when ``workers`` is 1 with
    no ``scheduler``, or when there are fewer than two items and no ``scheduler``; otherwise on the Dask
    scheduler at ``scheduler`` or on a ``LocalCluster`` of ``workers`` processes (default: one per core)."""
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise InputError(f"workers: expected a positive integer, got {workers!r}")
    if not parallel or (scheduler is None and (workers == 1 or len(items) < 2)):
        return [fn(x) for x in items]
    distributed = _distributed()
    if scheduler is not None:
        with distributed.Client(scheduler) as client:
            return list(client.gather(client.map(fn, list(items), pure=False)))
    n = min(workers or os.cpu_count() or 1, len(items))
    with distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address="127.0.0.1:0") as cluster, distributed.Client(cluster) as client:
        return list(client.gather(client.map(fn, list(items), pure=False)))
