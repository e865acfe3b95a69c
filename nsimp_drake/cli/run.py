"""`nsimp-drake run`: simulate one scenario file and write everything a run produces."""

from __future__ import annotations

from pathlib import Path

from pydrake.common.yaml import yaml_dump_typed

from nsimp_drake.experiments.metrics import compute_metrics, write_metrics_json
from nsimp_drake.experiments.run_log import RunLog
from nsimp_drake.experiments.scenario import Scenario, load_scenario
from nsimp_drake.experiments.simulation import simulate
from nsimp_drake.viz.plotting import plot_run
from nsimp_drake.viz.replay import write_recording_html

__all__ = ["run_scenario_file", "write_replay"]

REPLAY_FILE_NAME = "recording.html"


def write_replay(log: RunLog, scenario: Scenario, run_dir: Path) -> Path:
    """Writes the run's self-contained Meshcat replay, `run_dir/recording.html`."""
    return write_recording_html(log, scenario, Path(run_dir) / REPLAY_FILE_NAME)


def run_scenario_file(path: str | Path, out_dir: str | Path, duration_s: float | None = None,
                      overrides: str | None = None, graphviz: bool = False) -> dict:
    """Simulates one scenario file and writes its outputs into `out_dir`; returns the metrics."""
    scenario = load_scenario(path, overrides)
    if duration_s is not None:
        scenario.duration_s = duration_s
        scenario.metrics_start_s = min(scenario.metrics_start_s, 0.5 * duration_s)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    # As run: with the arm's own values in the fields left to the arm (Scenario.resolved).
    (out_dir / "scenario.yaml").write_text(yaml_dump_typed(scenario.resolved(), schema=Scenario))
    log, handles = simulate(scenario, graphviz_path=out_dir / "diagram.dot" if graphviz else None)
    log.save_npz(out_dir / "log.npz")
    metrics = compute_metrics(log, scenario.metrics_start_s)
    write_metrics_json(metrics, out_dir / "metrics.json")
    plot_run(log, out_dir)
    write_replay(log, scenario, out_dir)
    return metrics
