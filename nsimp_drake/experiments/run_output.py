"""Outputs that never lie: a run's folder appears whole or not at all, and says how it ended.

`OutputFolder` checks `--out` before anything runs (it may be new, an empty folder, or
an earlier run's folder with `--overwrite`), then everything is written into a
temporary folder beside it, which is moved into place at the end, replacing an earlier
run wholly. `write_run` writes one run's files into a folder: `scenario.yaml`, `log.npz`
(if the run has samples) and `metrics.json` (always, with the run's `status`), each
atomically (a temporary file, then a rename), then the optional extras (plots, a
replay), which a signal drops whole.
"""

from __future__ import annotations

import errno
import os
import shutil
import signal
import tempfile
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from pydrake.common.yaml import yaml_dump_typed

from nsimp_drake.experiments.interrupts import (
    Interrupted,
    interruptible,
    pending_signal,
)
from nsimp_drake.experiments.metrics import (
    compute_metrics,
    metric_definitions,
    write_metrics_json,
)
from nsimp_drake.experiments.run_log import RunLog
from nsimp_drake.experiments.run_status import RunStatus, one_line
from nsimp_drake.experiments.scenario import Scenario
from nsimp_drake.validation import FieldError

__all__ = ["RUN_MARKERS", "Extra", "OutputFolder", "atomic_file", "write_run"]

RUN_MARKERS = ("metrics.json", "comparison.json", "benchmark.json")
"""Files that mark a folder as holding an earlier run (of `run`, `compare` or `bench`)."""

Extra = Callable[[RunLog, Scenario, Path], Any]
"""An optional output of a run, written into its folder: (log, scenario, run folder)."""


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_file(path: Path) -> Iterator[Path]:
    """A temporary path beside `path` to write into; renamed to `path` only on success."""
    path = Path(path)
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(handle)
    try:
        yield Path(temporary)
        os.chmod(temporary, 0o666 & ~_umask())  # as open() would have made it, not 0600
        os.replace(temporary, path)
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)


class OutputFolder:
    """The `--out` folder of a command: checked first, written in a stage, moved in at the end."""

    def __init__(self, out: str | Path, overwrite: bool = False, argument: str = "--out"):
        self.out = Path(out)
        self.argument = argument
        self._stage: Path | None = None
        self._created: list[Path] = []
        allowed = ("a new folder, an empty one, or an earlier run's folder with --overwrite "
                   "(which replaces it wholly)")
        if self.out.exists() and not self.out.is_dir():
            raise FieldError(argument, allowed, str(self.out), "an existing file")
        if self.out.is_dir() and any(self.out.iterdir()):
            if not any((self.out / marker).is_file() for marker in RUN_MARKERS):
                raise FieldError(argument, allowed, str(self.out),
                                 "it holds files that are not a run; they are left alone")
            if not overwrite:
                raise FieldError(argument, allowed, str(self.out),
                                 "it holds an earlier run; give --overwrite to replace it")
        ancestor = self.out.absolute().parent
        while not ancestor.exists():
            ancestor = ancestor.parent
        if not ancestor.is_dir():
            raise FieldError(argument, allowed, str(self.out), f"{ancestor} is a file")

    def refusal(self, error: OSError) -> FieldError:
        """The one-line refusal of an OS error while writing `--out` (read-only, disk full)."""
        reason = error.strerror or str(error)
        if error.filename is not None:
            where = Path(error.filename).parent
            if self._stage is not None and where.is_relative_to(self._stage):
                where = self.out / where.relative_to(self._stage)  # not the temporary name
            reason = f"cannot write in {where}: {reason}"
        if error.errno == errno.ENOSPC:
            reason += "; nothing was kept"
        return FieldError(self.argument, "a folder that can be written", str(self.out), reason)

    @contextmanager
    def staging(self) -> Iterator[Path]:
        """A temporary folder beside `--out` to write into; moved into place if the block ends
        normally, removed (with any parent folder made for it) if it raises."""
        try:
            self._stage = self._make_stage()
        except OSError as error:
            self._discard()
            raise self.refusal(error) from error
        try:
            yield self._stage
        except OSError as error:
            refusal = self.refusal(error)
            self._discard()
            raise refusal from error
        except BaseException:
            self._discard()
            raise
        try:
            self._commit()
        except OSError as error:
            refusal = self.refusal(error)
            self._discard()
            raise refusal from error

    def _make_stage(self) -> Path:
        parent = self.out.absolute().parent
        missing = []
        while not parent.exists():
            missing.append(parent)
            parent = parent.parent
        for folder in reversed(missing):
            folder.mkdir()
            self._created.append(folder)
        stage = Path(tempfile.mkdtemp(prefix=f".{self.out.name}.partial-", dir=self.out.parent))
        stage.chmod(0o777 & ~_umask())  # as mkdir would have made it, not 0700
        return stage

    def _commit(self) -> None:
        # No signal between the renames: --out holds the old run or the new one, never neither.
        blocked = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
        try:
            old = None
            if self.out.is_dir() and any(self.out.iterdir()):
                old = Path(tempfile.mkdtemp(prefix=f".{self.out.name}.old-", dir=self.out.parent))
                os.replace(self.out, old)
            os.replace(self._stage, self.out)
            self._stage = None
            if old is not None:
                shutil.rmtree(old, ignore_errors=True)
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, blocked)

    def _discard(self) -> None:
        if self._stage is not None:
            shutil.rmtree(self._stage, ignore_errors=True)
            self._stage = None
        for folder in reversed(self._created):
            try:
                folder.rmdir()
            except OSError:
                break
        self._created = []


def write_run(run_dir: Path, scenario: Scenario, log: RunLog | None, status: RunStatus,
              extras: Sequence[Extra] = ()) -> dict:
    """Writes one run into `run_dir` and returns its metrics (with `status` first).

    `log` is None for a run stopped before its first sample: then only scenario.yaml and
    metrics.json are written. The extras run after the essential files; a SIGINT or
    SIGTERM during them removes what they wrote, and the run is then marked interrupted
    (its log.npz and metrics.json are written again to say so); an error in them removes
    what they wrote too, and marks a completed run failed, with the error as its reason.
    A signal received earlier, while the essential files were written, marks the run
    interrupted before the extras, which are then skipped.
    """
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    with atomic_file(run_dir / "scenario.yaml") as path:
        # As run: with the arm's own values in the fields left to the arm (Scenario.resolved).
        path.write_text(yaml_dump_typed(scenario.resolved(), schema=Scenario), encoding="utf-8")
    metrics = _write_essentials(run_dir, scenario, log, status)
    if log is None or not extras:
        return metrics
    before = set(run_dir.iterdir())
    try:
        with interruptible():
            for extra in extras:
                extra(log, scenario, run_dir)
    except Interrupted as interrupt:
        _remove_new(run_dir, before)
        if log.status.state != "interrupted":
            log.status = RunStatus("interrupted", f"{interrupt.signal_name} while writing the "
                                   "plots and replay (not written)", float(log.t[-1]),
                                   signal=interrupt.signal_name)
            metrics = _write_essentials(run_dir, scenario, log, log.status)
    except Exception as error:  # noqa: BLE001 - the run's files stay, and it says what failed
        _remove_new(run_dir, before)
        if log.status.completed:
            log.status = RunStatus("failed", "the plots and replay could not be written: "
                                   + one_line(error), float(log.t[-1]))
            metrics = _write_essentials(run_dir, scenario, log, log.status)
    return metrics


def _remove_new(run_dir: Path, before: set[Path]) -> None:
    for path in set(run_dir.iterdir()) - before:
        shutil.rmtree(path) if path.is_dir() else path.unlink()


def _write_essentials(run_dir: Path, scenario: Scenario, log: RunLog | None,
                      status: RunStatus) -> dict:
    if log is not None:
        with atomic_file(run_dir / "log.npz") as path:
            log.save_npz(path)
        metrics = compute_metrics(log, scenario.metrics_start_s)
    else:  # no samples: the status, and no value for any metric
        metrics = {**status.as_metrics(), **{key: None for key in metric_definitions()
                                             if not key.startswith("status")}}
    with atomic_file(run_dir / "metrics.json") as path:
        write_metrics_json(metrics, path)
    name = pending_signal()
    if name is not None and log is not None and log.status.state != "interrupted":
        log.status = RunStatus("interrupted", f"{name} while writing the outputs",
                               float(log.t[-1]), signal=name)
        return _write_essentials(run_dir, scenario, log, log.status)
    return metrics
