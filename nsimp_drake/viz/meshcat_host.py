"""Every Meshcat server of the package: bound to localhost, and one per process for replays.

pydrake's default host is `*`, which serves on every interface: anyone on the network
could watch, and during `inspect` push the arm or change its gains. So servers are made
here only, on `localhost` unless the caller asks for another interface (`inspect --host`).

Static replays need a Meshcat only to build the scene and write `StaticHtml()`: they
share one per process (`replay_meshcat`), cleared before each use, and
`close_replay_meshcat` stops it.
"""

from __future__ import annotations

import gc
import logging

from pydrake.geometry import Meshcat, MeshcatParams

__all__ = ["LOCALHOST", "close_replay_meshcat", "make_meshcat", "replay_meshcat"]

LOCALHOST = "localhost"

_replay_meshcat: Meshcat | None = None


def make_meshcat(host: str = LOCALHOST, port: int | None = None) -> Meshcat:
    """A new Meshcat server on `host` (localhost by default), on `port` or a free one from 7000."""
    return Meshcat(MeshcatParams(host=host, port=port))


def replay_meshcat() -> Meshcat:
    """The process's Meshcat for static replays (on localhost), emptied: no scene, no
    recording, no controls."""
    global _replay_meshcat
    if _replay_meshcat is None:
        drake_log = logging.getLogger("drake")
        level = drake_log.level
        drake_log.setLevel(logging.WARNING)  # its URL means nothing: no one is to open it
        try:
            _replay_meshcat = make_meshcat()
        finally:
            drake_log.setLevel(level)
    _replay_meshcat.Delete()
    _replay_meshcat.DeleteRecording()
    _replay_meshcat.DeleteAddedControls()
    return _replay_meshcat


def close_replay_meshcat() -> None:
    """Stops the replay Meshcat; a later replay starts a new one."""
    global _replay_meshcat
    if _replay_meshcat is not None:
        _replay_meshcat = None
        # Its server stops with its last reference; replay diagrams hold some in cycles.
        gc.collect()
