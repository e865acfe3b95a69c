"""The comparison's tables: the article's figures beside every variant's, per condition, as
Markdown, CSV, JSON and aligned text."""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import TYPE_CHECKING

from nsimp_drake.experiments.run_status import RunStatus

if TYPE_CHECKING:
    from nsimp_drake.experiments.comparison import ComparisonConfig

__all__ = ["ARTICLE_FIGURES", "RUN_KINDS", "TABLE_ROWS", "print_tables", "table_rows",
           "write_tables"]

# The seed article's "Comparative Results" table: (PID, impedance control).
ARTICLE_FIGURES = {
    "rms_position_error_m": ("8.7e-3", "2.1e-3"),
    "peak_position_error_m": ("2.4e-2", "5.8e-3"),
    "rms_orientation_error_rad": ("5.1e-2", "1.3e-2"),
    "torque_smoothness_Nm": ("High", "Low"),
    "rms_nu": ("None / Unstructured", "Active Compliance"),
    "settling_time_s": ("> 3.0", "< 1.5"),
}

# Rows of the table: (key in the run's metrics, which run, label, unit scale, unit).
TABLE_ROWS = (
    ("rms_position_error_m", "tracking", "RMS position error", 1e3, "mm"),
    ("peak_position_error_m", "tracking", "Peak position error", 1e3, "mm"),
    ("rms_orientation_error_rad", "tracking", "RMS orientation error", 1e3, "mrad"),
    ("torque_smoothness_Nm", "tracking", "Joint torque smoothness, mean ‖Δτ‖ per step", 1.0, "N m"),
    ("saturation_count", "tracking", "Torque saturation (control steps)", 1.0, ""),
    ("rms_nu", "tracking", "Null-space use: RMS ‖ν‖", 1.0, "rad/s"),
    ("min_joint_limit_margin_rad", "tracking", "Null-space use: joint-limit margin", 1.0, "rad"),
    ("settling_time_s", "collision", "Settling time after the collision", 1.0, "s"),
    ("max_ee_deviation_during_disturbance_m", "collision", "Hand deviation after the collision",
     1e3, "mm"),
    ("steady_offset_m", "tracking", "Steady offset at the final hold", 1e3, "mm"),
    ("max_ee_deviation_during_disturbance_m", "push", "Hand deviation in a null-space push", 1e3,
     "mm"),
    ("max_nullspace_deflection_rad", "push", "Null-space deflection in the push", 1.0, "rad"),
)
RUN_KINDS = ("tracking", "collision", "push")
ARTICLE_ROWS_BY_TASK = {"settling_time_s": "collision"}


def _cell(metrics: dict, key: str, scale: float) -> str:
    """A table cell; a run that did not complete says how it ended beside its value."""
    value, state = metrics.get(key), metrics.get("status", "completed")
    if value is None:
        text = "not settled" if key == "settling_time_s" and state == "completed" else "n/a"
    elif isinstance(value, int):
        text = str(value)
    else:
        text = f"{value * scale:.3g}"
    return text if state == "completed" else f"{text} ({state})"


def table_rows(config: ComparisonConfig, results: dict, condition: str) -> list[list[str]]:
    """The table of one condition as rows of strings: header first."""
    header = ["Metric", "Article PID", "Article impedance"] + [v.label for v in config.variants]
    rows = [header]
    for key, kind, label, scale, unit in TABLE_ROWS:
        article_task = ARTICLE_ROWS_BY_TASK.get(key, "tracking")
        article = ARTICLE_FIGURES.get(key, ("", "")) if kind == article_task else ("", "")
        if article != ("", "") and unit == "mm" and key.endswith("_m"):
            article = tuple(f"{float(a) * 1e3:.3g}" for a in article)
        if article != ("", "") and unit == "mrad":
            article = tuple(f"{float(a) * 1e3:.3g}" for a in article)
        cells = [_cell(results[condition][v.name][kind], key, scale) for v in config.variants]
        rows.append([f"{label} [{unit}]" if unit else label, *article, *cells])
    return rows


def stopped_runs(config: ComparisonConfig, results: dict, condition: str) -> list[str]:
    """One line per run of `condition` that did not complete (e.g. the safety monitor tripped
    it): its cells cover the run up to where it stopped."""
    lines = []
    for variant in config.variants:
        for kind in RUN_KINDS:
            status = RunStatus.from_metrics(results[condition][variant.name][kind])
            if not status.completed:
                at = "" if status.time_s is None else f" at t = {status.time_s:.3f} s"
                lines.append(f"{variant.label}, {kind}: {status.state}{at} ({status.reason}); "
                             "its figures cover the run up to then")
    return lines


def write_tables(config: ComparisonConfig, results: dict, out_dir: Path) -> None:
    """Writes comparison.md, comparison.csv and comparison.json into `out_dir`."""
    out_dir.mkdir(parents=True, exist_ok=True)
    markdown = [f"# {config.name}", ""]
    with open(out_dir / "comparison.csv", "w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(["condition", "variant", "label", "task", "metric", "value"])
        for condition in config.conditions:
            rows = table_rows(config, results, condition.name)
            markdown += [f"## Condition: {condition.name}", "",
                         "| " + " | ".join(rows[0]) + " |",
                         "|" + "---|" * len(rows[0])]
            markdown += ["| " + " | ".join(row) + " |" for row in rows[1:]]
            markdown.append("")
            stopped = stopped_runs(config, results, condition.name)
            if stopped:
                markdown += [f"- {line}" for line in stopped] + [""]
            for variant in config.variants:
                for kind in RUN_KINDS:
                    for key, value in results[condition.name][variant.name][kind].items():
                        if not isinstance(value, (list, dict)):
                            writer.writerow([condition.name, variant.name, variant.label, kind, key,
                                             "" if value is None else value])
    (out_dir / "comparison.md").write_text("\n".join(markdown))
    labels = {v.name: v.label for v in config.variants}
    (out_dir / "comparison.json").write_text(json.dumps(
        {"name": config.name, "labels": labels, "article": ARTICLE_FIGURES, "results": results},
        indent=2))


def print_tables(config: ComparisonConfig, results: dict, emit=print) -> None:
    """Prints each condition's table as aligned text, laid out like the article's."""
    for condition in config.conditions:
        rows = table_rows(config, results, condition.name)
        widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
        emit(f"\n{config.name} — condition: {condition.name}")
        for k, row in enumerate(rows):
            emit("  ".join(cell.ljust(width) for cell, width in zip(row, widths)))
            if k == 0:
                emit("  ".join("-" * width for width in widths))
        for line in stopped_runs(config, results, condition.name):
            emit(f"  note: {line}")
