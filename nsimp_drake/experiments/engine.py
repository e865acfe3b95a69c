"""The one engine that runs many simulations: Dask distributed, or in this process.

Every many-run job of the project (a sweep, a campaign, the controller comparison) hands
the engine a picklable function and a list of batches; the engine yields each batch's
result as it arrives, in completion order. Where it runs:

- `workers=0`: in this process, one batch after another (for debugging, and the
  reference the parallel runs must equal);
- `workers=N` (the default, 2): a `LocalCluster` of N worker processes with one thread
  each; its scheduler, workers and their HTTP server (on a free port) listen on
  127.0.0.1 only. Threads would not help: every Python `LeafSystem` callback holds
  the GIL, so one thread per process is the fastest layout (measured: threads lose to
  serial). Their statistical profiler is off (see `_LOCAL_WORKER_CONFIG`);
- `scheduler="tcp://HOST:PORT"`: an existing cluster, e.g. `dask scheduler` and
  `dask worker tcp://HOST:PORT --nthreads 1` started by hand, or a SLURM/PBS cluster from
  dask-jobqueue. Its workers need the same nsimp_drake installed, and a shared file
  system for jobs that write files (the comparison does; sweeps return rows only).
  Start its workers with `DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False` for the
  local workers' speed.

The first batch on each worker pays for importing Drake and building the first diagram
(a few seconds); batching several runs per task spreads that cost.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any

from nsimp_drake.experiments.interrupts import Interrupted, pending_signal

__all__ = ["DEFAULT_WORKERS", "STOP_GRACE_S", "run_batches"]

DEFAULT_WORKERS = 2
STOP_GRACE_S = 30.0
"""After SIGINT or SIGTERM, how long the engine waits for the batches still out (which stop
at their next step) before it gives them up and raises `Interrupted` [s, wall clock]."""
_POLL_S = 0.25  # how often the engine looks for a signal while it waits [s]
# The local workers' statistical profiler (for the dashboard's profile page) takes the GIL
# every 10 ms to walk the running task's stack; a simulation's Python callbacks sit under
# Drake's C++ frames, and the seed benchmark simulated 10-20 % slower in such a worker than
# in a plain process (paired runs on 2 cores). The GIL monitor (which samples the GIL
# every 1 ms where gilknocker is installed) is off for the same reason.
_LOCAL_WORKER_CONFIG = {"distributed.worker.profile.enabled": False,
                        "distributed.admin.system-monitor.gil.enabled": False}


def _warm_up() -> None:
    """Imports what every run needs, so that the first batch on a worker does not pay for it.

    It also makes the worker ignore SIGINT: Ctrl-C in a terminal reaches every process of
    the job, and a worker that shut down on it would lose its run. The process that
    submitted the job decides what a signal means (the comparison stops its runs through a
    stop file, see `experiments.interrupts`). Runs in the worker's main thread.
    """
    import signal

    import nsimp_drake.experiments.simulation  # noqa: F401

    signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextmanager
def _sigint_blocked() -> Iterator[None]:
    """Inside, this thread does not take SIGINT (it stays pending until the end), and the
    threads and processes it starts inherit that: Ctrl-C in a terminal reaches every process
    of the job, and the workers must not die of it, even before `_warm_up` has run."""
    import signal

    previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


@contextmanager
def _client(workers: int, scheduler: str | None):
    import dask
    from dask.distributed import Client, LocalCluster

    if scheduler:
        client = Client(scheduler, timeout="30s")
        try:
            yield client
        finally:
            client.close()
        return
    with _sigint_blocked(), dask.config.set(_LOCAL_WORKER_CONFIG):
        cluster = LocalCluster(n_workers=workers, processes=True, threads_per_worker=1,
                               host="127.0.0.1", dashboard_address="127.0.0.1:0")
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
    After a signal (`experiments.interrupts`) it keeps yielding what arrives, and raises
    `Interrupted` if batches are still out `STOP_GRACE_S` later (a worker that died).
    """
    if not batches:
        return
    if workers == 0 and not scheduler:
        for batch in batches:
            yield function(batch)
        return
    from dask.distributed import wait

    with _client(workers, scheduler) as client:
        client.run(_warm_up)
        futures = [client.submit(function, batch, pure=False) for batch in batches]
        pending = set(futures)
        signalled_at = None
        try:
            while pending:
                try:
                    done, pending = wait(pending, timeout=_POLL_S, return_when="FIRST_COMPLETED")
                except TimeoutError:
                    done = set()
                for future in done:
                    yield future.result()
                name = pending_signal()
                if name is not None and pending:
                    signalled_at = signalled_at or time.monotonic()
                    if time.monotonic() - signalled_at > STOP_GRACE_S:
                        raise Interrupted(name)
        finally:
            client.cancel(futures)
