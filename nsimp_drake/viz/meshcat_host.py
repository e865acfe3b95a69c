"""Every Meshcat server of the package: bound to localhost, and one per process for replays.

pydrake's default host is `*`, which serves on every interface: anyone on the network
could watch, and during `inspect` push the arm or change its gains. So servers are made
here only, on `localhost` unless the caller asks for another interface (`inspect --host`).

Static replays need a Meshcat only to build the scene and write `StaticHtml()`: they
share one per thread (`replay_meshcat`; a process runs them on one thread), cleared before
each use, and `close_replay_meshcat` stops it.
"""

from __future__ import annotations

import gc
import logging
import threading

from pydrake.geometry import Meshcat, MeshcatParams

__all__ = ["LOCALHOST", "close_replay_meshcat", "make_meshcat", "replay_meshcat"]

LOCALHOST = "localhost"

# One per thread: Drake asserts that a Meshcat is used and destroyed on the thread that made
# it, and a Dask worker runs its tasks on a thread of its own. A thread's locals are freed on
# that thread when it ends, so its Meshcat is too.
_replay = threading.local()


def make_meshcat(host: str = LOCALHOST, port: int | None = None) -> Meshcat:
    """A new Meshcat server on `host` (localhost by default), on `port` or a free one from 7000."""
    return Meshcat(MeshcatParams(host=host, port=port))


def replay_meshcat() -> Meshcat:
    """This thread's Meshcat for static replays (on localhost), emptied: no scene, no
    recording, no controls."""
    meshcat = getattr(_replay, "meshcat", None)
    if meshcat is None:
        drake_log = logging.getLogger("drake")
        level = drake_log.level
        drake_log.setLevel(logging.WARNING)  # its URL means nothing: no one is to open it
        try:
            meshcat = _replay.meshcat = make_meshcat()
        finally:
            drake_log.setLevel(level)
    meshcat.Delete()
    meshcat.DeleteRecording()
    meshcat.DeleteAddedControls()
    return meshcat


def close_replay_meshcat() -> None:
    """Stops this thread's replay Meshcat; a later replay starts a new one."""
    if getattr(_replay, "meshcat", None) is not None:
        _replay.meshcat = None
        # Its server stops with its last reference; replay diagrams hold some in cycles.
        gc.collect()
