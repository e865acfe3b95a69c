"""The one engine that runs many simulations: Dask distributed, or in this process.

Every many-run job of the project (a sweep, a campaign, the controller comparison) hands
the engine a picklable function and a list of batches; the engine yields each batch's
result as it arrives, in completion order. Where it runs:

- `workers=0`: in this process, one batch after another (for debugging, and the
  reference the parallel runs must equal);
- `workers=N` (the default, 2): a `LocalCluster` of N worker processes with one thread
  each, on 127.0.0.1. Threads would not help: every Python `LeafSystem` callback holds
  the GIL, so one thread per process is the fastest layout (measured: threads lose to
  serial);
- `scheduler="tcp://HOST:PORT"`: an existing cluster, e.g. `dask scheduler` and
  `dask worker tcp://HOST:PORT --nthreads 1` started by hand, or a SLURM/PBS cluster from
  dask-jobqueue. Its workers need the same nsimp_drake installed, and a shared file
  system for jobs that write files (the comparison does; sweeps return rows only).

The first batch on each worker pays for importing Drake and building the first diagram
(a few seconds); batching several runs per task spreads that cost.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any

__all__ = ["DEFAULT_WORKERS", "run_batches"]

DEFAULT_WORKERS = 2


def _warm_up() -> None:
    """Imports what every run needs, so that the first batch on a worker does not pay for it."""
    import nsimp_drake.experiments.simulation  # noqa: F401


@contextmanager
def _client(workers: int, scheduler: str | None):
    from dask.distributed import Client, LocalCluster

    if scheduler:
        client = Client(scheduler, timeout="30s")
        try:
            yield client
        finally:
            client.close()
        return
    cluster = LocalCluster(n_workers=workers, processes=True, threads_per_worker=1,
                           host="127.0.0.1", dashboard_address=None)
    client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close()


def run_batches(function: Callable[[Any], Any], batches: Sequence[Any], *, workers: int = 2,
                scheduler: str | None = None) -> Iterator[Any]:
    """Yields `function(batch)` for every batch, in the order the results arrive.

    `function` and the batches must pickle (a module-level function, plain data such as
    scenario YAML text). `workers=0` runs in this process; otherwise on a LocalCluster of
    `workers` processes, or on the cluster at `scheduler` when given. An exception in a
    batch propagates here; functions that must not stop the whole job catch their own.
    """
    if not batches:
        return
    if workers == 0 and not scheduler:
        for batch in batches:
            yield function(batch)
        return
    from dask.distributed import as_completed

    with _client(workers, scheduler) as client:
        client.run(_warm_up)
        futures = [client.submit(function, batch, pure=False) for batch in batches]
        try:
            for future in as_completed(futures):
                yield future.result()
        finally:
            client.cancel(futures)
