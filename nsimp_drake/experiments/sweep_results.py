"""A sweep's results on disk, and what they add up to.

`ResultsStore` keeps one JSON line per finished run in `results.jsonl`, appended and
flushed to disk batch by batch (a crash loses nothing already written; a line cut off
by the crash is dropped when the store is reopened), and writes `results.parquet` from
them. `plan.json` records which runs the sweep has, so that a rerun into the same
folder finishes the same sweep, and a different sweep is refused.

`summarize` gives the fractions of runs completed, tripped, failed and unstable, and the
median, 95th percentile and maximum of the hand deviation, the settling time and the
torque use. A run is *unstable* when it failed or when its hand error had not settled
back into its band by the end of the run (`settling_time_s` null).
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from nsimp_drake.validation import FieldError

__all__ = ["SUMMARY_METRICS", "ResultsStore", "is_unstable", "reproduce_command", "summarize",
           "worst_runs", "write_report"]

RESULTS_JSONL = "results.jsonl"
RESULTS_PARQUET = "results.parquet"
PLAN_JSON = "plan.json"

SUMMARY_METRICS = {
    "max_ee_deviation_during_disturbance_m": ("hand deviation", 1e3, "mm"),
    "settling_time_s": ("settling time", 1.0, "s"),
    "peak_torque_fraction": ("torque use (peak τ / limit)", 100.0, "%"),
}


def _write_atomically(path: Path, data: bytes) -> None:
    temporary = path.with_name(f".{path.name}.tmp")
    with open(temporary, "wb") as stream:
        stream.write(data)
        stream.flush()
        os.fsync(stream.fileno())
    os.replace(temporary, path)


@dataclass
class ResultsStore:
    """The rows of one sweep in `directory`; see the module docstring."""

    directory: Path
    run_ids: list[str]
    rows_by_id: dict[str, dict[str, Any]] = field(default_factory=dict)

    @property
    def done(self) -> set[str]:
        """Ids of the runs that have a row."""
        return set(self.rows_by_id)

    @classmethod
    def open(cls, directory: str | Path, run_ids: list[str], sweep_text: str) -> "ResultsStore":
        """Opens (or starts) the results of the sweep whose plan is `run_ids`.

        Raises FieldError naming `--out` if the folder holds another sweep's results.
        """
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        plan = {"run_ids": run_ids,
                "sweep_sha256": hashlib.sha256(sweep_text.encode("utf-8")).hexdigest()}
        plan_path = directory / PLAN_JSON
        if plan_path.exists():
            if json.loads(plan_path.read_text()) != plan:
                raise FieldError("--out", "a new folder, or this sweep's own (a rerun runs only "
                                 "what is missing)", str(directory), "it holds the results of "
                                 "another sweep, or of another version of this sweep file")
        else:
            _write_atomically(plan_path, json.dumps(plan).encode("utf-8"))
        store = cls(directory, run_ids)
        path = directory / RESULTS_JSONL
        if path.exists():
            text = path.read_text(encoding="utf-8")
            complete, _, partial = text.rpartition("\n")
            if partial:  # a line cut off by a crash: drop it
                _write_atomically(path, (complete + "\n" if complete else "").encode("utf-8"))
            for line in complete.splitlines():
                row = json.loads(line)
                store.rows_by_id[row["run_id"]] = row
        return store

    def append(self, rows: list[dict[str, Any]]) -> None:
        """Adds the rows of finished runs, on disk before returning."""
        with open(self.directory / RESULTS_JSONL, "a", encoding="utf-8") as stream:
            for row in rows:
                stream.write(json.dumps(row, allow_nan=False) + "\n")
            stream.flush()
            os.fsync(stream.fileno())
        for row in rows:
            self.rows_by_id[row["run_id"]] = row

    def rows(self) -> list[dict[str, Any]]:
        """The rows in plan order (runs not done yet are left out)."""
        return [self.rows_by_id[run_id] for run_id in self.run_ids if run_id in self.rows_by_id]

    def write_parquet(self) -> Path:
        """Writes every row into `results.parquet` (pyarrow), atomically."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        rows = self.rows()
        columns = sorted({key for row in rows for key in row})
        table = pa.Table.from_pylist([{key: row.get(key) for key in columns} for row in rows])
        path = self.directory / RESULTS_PARQUET
        temporary = path.with_name(f".{path.name}.tmp")
        pq.write_table(table, temporary)
        os.replace(temporary, path)
        return path


def is_unstable(row: dict[str, Any]) -> bool:
    """Failed, or the hand had not settled back into its band by the end of the run."""
    return row.get("status") == "failed" or row.get("settling_time_s") is None


def _stats(values: list[float]) -> dict[str, float | None]:
    if not values:
        return {"median": None, "p95": None, "max": None}
    array = np.asarray(values, float)
    return {"median": float(np.median(array)), "p95": float(np.percentile(array, 95.0)),
            "max": float(np.max(array))}


def summarize(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Fractions of outcomes and the statistics of `SUMMARY_METRICS` (module docstring)."""
    count = len(rows)
    fractions = {state: sum(row.get("status") == state for row in rows) / count if count else 0.0
                 for state in ("completed", "tripped", "failed")}
    fractions["unstable"] = sum(is_unstable(row) for row in rows) / count if count else 0.0
    stats = {key: _stats([row[key] for row in rows if row.get(key) is not None])
             for key in SUMMARY_METRICS}
    return {"runs": count, "fractions": fractions,
            "unstable_count": sum(is_unstable(row) for row in rows),
            "not_settled_count": sum(row.get("settling_time_s") is None for row in rows),
            "statistics": stats}


def worst_runs(rows: list[dict[str, Any]], count: int = 5) -> list[dict[str, Any]]:
    """The unstable runs first, then the largest hand deviations."""
    def badness(row):
        deviation = row.get("max_ee_deviation_during_disturbance_m")
        return (is_unstable(row), -np.inf if deviation is None else deviation)

    return sorted(rows, key=badness, reverse=True)[:count]


def reproduce_command(scenario_file: Path, run_id: str) -> str:
    """The command that runs one sweep run alone from its saved scenario."""
    return f"nsimp-drake run {scenario_file} --out runs/{run_id}"


def write_report(title: str, summary: dict[str, Any], worst: list[tuple[dict, str]],
                 directory: Path) -> str:
    """Writes `summary.json` and `summary.md` into `directory`; returns the markdown.

    `worst` pairs each worst run's row with the command that reproduces it.
    """
    fractions = summary["fractions"]
    lines = [f"# {title}", "",
             f"{summary['runs']} runs: {100 * fractions['completed']:.1f} % completed, "
             f"{100 * fractions['tripped']:.1f} % tripped, {100 * fractions['failed']:.1f} % "
             f"failed, {100 * fractions['unstable']:.1f} % unstable "
             f"({summary['unstable_count']} runs; unstable = failed, or the hand not settled "
             "back into its band by the end of the run).", "",
             "| metric | median | p95 | max |", "|---|---|---|---|"]
    for key, (label, scale, unit) in SUMMARY_METRICS.items():
        stats = summary["statistics"][key]
        cells = ["—" if stats[name] is None else f"{scale * stats[name]:.3g}"
                 for name in ("median", "p95", "max")]
        lines.append(f"| {label} [{unit}] | " + " | ".join(cells) + " |")
    lines += ["", "Worst runs (each reproduced alone by its command):", ""]
    for row, command in worst:
        deviation = row.get("max_ee_deviation_during_disturbance_m")
        shown = "—" if deviation is None else f"{1e3 * deviation:.3g} mm"
        lines.append(f"- `{row['run_id']}` ({row.get('status')}, hand deviation {shown}"
                     f"{', unstable' if is_unstable(row) else ''}): `{command}`")
    text = "\n".join(lines) + "\n"
    _write_atomically(directory / "summary.md", text.encode("utf-8"))
    report = {**summary, "worst": [{"run_id": row["run_id"], "command": command}
                                   for row, command in worst]}
    _write_atomically(directory / "summary.json", json.dumps(report, indent=2).encode("utf-8"))
    return text
