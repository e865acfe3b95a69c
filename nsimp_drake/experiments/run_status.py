"""How a run ended, and the exit code the command line gives for it (DESIGN.md §3b).

Every run ends in one of four states:

- `completed`: it simulated its whole duration;
- `tripped`: the safety monitor stopped it (a NaN, a limit, a task error too large);
- `failed`: it raised while running (the log holds what came before);
- `interrupted`: SIGINT or SIGTERM stopped it.

`metrics.json` carries the state as `status` and the rest of `RunStatus` beside it.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

__all__ = [
    "EXIT_CODES",
    "EXIT_CODE_HELP",
    "EXIT_INPUT_REFUSED",
    "RUN_STATES",
    "RunStatus",
    "RunStopped",
    "experiment_exit_code",
    "exit_code",
    "one_line",
]

RUN_STATES = ("completed", "tripped", "failed", "interrupted")
EXIT_INPUT_REFUSED = 2
EXIT_CODES = {"completed": 0, "tripped": 3, "failed": 4, "interrupted": 130}
"""Exit code per state; an interrupt by SIGTERM exits 143 instead of 130 (128 + signal)."""
EXIT_CODE_HELP = """exit codes:
  0    completed: every run simulated its whole duration
  2    input refused: one line on stderr names the file or option, the field, what is
       allowed and the value given; nothing was written
  3    tripped: the safety monitor stopped the run (diverged, beyond a limit)
  4    failed: a run raised while running; its log up to then is saved
  130  interrupted by SIGINT (Ctrl-C); 143 by SIGTERM; what ran is saved
  A run that did not complete still writes metrics.json, whose "status" says how it ended.
  compare and sweep exit 0 when every run completed or tripped (their tables mark the
  trips, and stderr counts them), 4 if one failed, 130/143 if interrupted."""


@dataclass(frozen=True)
class RunStatus:
    """The end state of one run and why (times in simulated seconds)."""

    state: str = "completed"  # one of RUN_STATES
    reason: str = ""  # one line: what happened, e.g. "joint 4 beyond its velocity limit"
    time_s: float | None = None  # when it happened [s]; None for a completed run
    joint: str | None = None  # the joint concerned, by name, if any
    signal: str | None = None  # "SIGINT" or "SIGTERM" for an interrupted run

    def __post_init__(self) -> None:
        if self.state not in RUN_STATES:
            raise ValueError(f"RunStatus.state must be one of {RUN_STATES}, got {self.state!r}")

    @property
    def completed(self) -> bool:
        """True for a run that simulated its whole duration."""
        return self.state == "completed"

    @classmethod
    def from_metrics(cls, metrics: dict) -> RunStatus:
        """The status that `as_metrics` wrote into `metrics`."""
        return cls(metrics["status"], metrics.get("status_reason", ""),
                   metrics.get("status_time_s"), metrics.get("status_joint"),
                   metrics.get("status_signal"))

    def as_metrics(self) -> dict:
        """The keys `metrics.json` carries: `status`, `status_reason`, `status_time_s`,
        `status_joint`, `status_signal`."""
        fields = asdict(self)
        return {"status": fields.pop("state"),
                **{f"status_{key}": value for key, value in fields.items()}}


def exit_code(status: RunStatus) -> int:
    """The process exit code for a run that ended in `status`."""
    if status.state == "interrupted" and status.signal == "SIGTERM":
        return 143
    return EXIT_CODES[status.state]


def experiment_exit_code(statuses) -> int:
    """The exit code of a command that made several runs (a comparison, a sweep): that of
    the first interrupted run, else 4 if a run failed, else 0.

    A trip is one of the outcomes such a command measures (its tables mark it and stderr
    names it), so it does not fail the command; a single `run` that trips exits 3.
    """
    statuses = list(statuses)
    for state in ("interrupted", "failed"):
        for status in statuses:
            if status.state == state:
                return exit_code(status)
    return 0


def one_line(error: BaseException) -> str:
    """`Type: first line of the message`, for a status reason."""
    lines = str(error).strip().splitlines()
    return f"{type(error).__name__}: {lines[0]}" if lines else type(error).__name__


class RunStopped(Exception):
    """A run that stopped before its first sample: there is no log, only how it ended."""

    def __init__(self, status: RunStatus):
        super().__init__(f"{status.state}: {status.reason}")
        self.status = status
