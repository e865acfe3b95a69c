"""SIGINT and SIGTERM as a request to stop, so that a run stops cleanly and saves what it has.

Inside `catching_interrupts()` (the command line wraps each command in it) a signal only
records its name. `simulate` checks for it after every step and stops the Simulator,
so the log up to that step is kept; code between steps calls `raise_if_interrupted()`.
Inside `interruptible()` a signal raises `Interrupted` at once instead: for work that
can be dropped whole, such as plots and replays, whose files are written atomically.

Work spread over other processes or machines (the comparison on Dask) learns of a signal
through a stop file on the shared file system: the process that caught the signal writes
it (`stopping_with`), and `pending_signal()` reads it wherever `stop_file_watched` is on.
"""

from __future__ import annotations

import signal
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

__all__ = ["Interrupted", "catching_interrupts", "interruptible", "pending_signal",
           "raise_if_interrupted", "stop_file_watched", "stopping_with"]

_SIGNALS = (signal.SIGINT, signal.SIGTERM)
_received: list[str] = []
_raise_at_once = False
_on_signal: list[Callable[[str], None]] = []
_STOP_FILE_PERIOD_S = 0.05  # a stop file is looked at no more often than this (wall clock)
_watched: dict = {"path": None, "next_look": 0.0, "found": None}


class Interrupted(KeyboardInterrupt):
    """A run was asked to stop by `signal_name` ("SIGINT" or "SIGTERM")."""

    def __init__(self, signal_name: str):
        super().__init__(signal_name)
        self.signal_name = signal_name


def pending_signal() -> str | None:
    """The name of the first SIGINT or SIGTERM received while catching (here, or where the
    watched stop file was written), or None."""
    if _received:
        return _received[0]
    path = _watched["path"]
    if path is not None and _watched["found"] is None:
        now = time.monotonic()
        if now >= _watched["next_look"]:
            _watched["next_look"] = now + _STOP_FILE_PERIOD_S
            try:
                _watched["found"] = path.read_text().strip() or "SIGTERM"
            except OSError:
                pass
    return _watched["found"]


def raise_if_interrupted() -> None:
    """Raises Interrupted if a signal has been received."""
    name = pending_signal()
    if name is not None:
        raise Interrupted(name)


def _handle(signum: int, frame) -> None:
    _received.append(signal.Signals(signum).name)
    for callback in _on_signal:
        callback(_received[0])
    if _raise_at_once:
        raise Interrupted(_received[0])


@contextmanager
def stopping_with(path: Path) -> Iterator[None]:
    """Inside, a signal (or one already received) writes its name into the stop file `path`."""
    def write(name: str) -> None:
        path.write_text(name)

    _on_signal.append(write)
    try:
        if _received:
            write(_received[0])
        yield
    finally:
        _on_signal.remove(write)


@contextmanager
def stop_file_watched(path: Path) -> Iterator[None]:
    """Inside, `pending_signal()` also reports a signal written into the stop file `path`."""
    previous = dict(_watched)
    _watched.update(path=Path(path), next_look=0.0, found=None)
    try:
        yield
    finally:
        _watched.update(previous)


@contextmanager
def catching_interrupts() -> Iterator[None]:
    """Records SIGINT and SIGTERM instead of dying, for the duration (main thread only).

    Forgets any signal received before it.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _received.clear()
    previous = {s: signal.signal(s, _handle) for s in _SIGNALS}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


@contextmanager
def interruptible() -> Iterator[None]:
    """Inside, a signal (or one already received) raises Interrupted at once."""
    global _raise_at_once
    raise_if_interrupted()
    _raise_at_once = True
    try:
        yield
    finally:
        _raise_at_once = False
