"""`nsimp-drake run`: simulate one scenario file and write everything a run produces.

Everything is checked first: the scenario (with `--set` and `--duration`), the diagram it
makes (what Drake would assert on, a singular q0, a force on a body that cannot move) and
`--out`. Only then is a folder staged beside `--out`; it is moved into place at the end,
whatever happened to the run, with `metrics.json` saying how it ended.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from nsimp_drake.experiments.diagram import make_diagram
from nsimp_drake.experiments.run_log import RunLog
from nsimp_drake.experiments.run_output import OutputFolder, write_run
from nsimp_drake.experiments.run_status import RunStopped
from nsimp_drake.experiments.scenario import Scenario, load_scenario_located, shorten
from nsimp_drake.experiments.simulation import simulate
from nsimp_drake.viz.plotting import plot_run
from nsimp_drake.viz.replay import write_recording_html

__all__ = ["run_scenario_file", "write_plots", "write_replay"]

REPLAY_FILE_NAME = "recording.html"


def write_replay(log: RunLog, scenario: Scenario, run_dir: Path) -> Path:
    """Writes the run's self-contained Meshcat replay, `run_dir/recording.html`."""
    return write_recording_html(log, scenario, Path(run_dir) / REPLAY_FILE_NAME)


def write_plots(log: RunLog, scenario: Scenario, run_dir: Path) -> None:
    """Writes the run's PNG plots into `run_dir`."""
    plot_run(log, run_dir)


def run_scenario_file(path: str | Path, out_dir: str | Path, duration_s: float | None = None,
                      overrides: str | None = None, graphviz: bool = False, *,
                      overwrite: bool = False, progress: Callable[[str], None] = lambda line: None
                      ) -> dict:
    """Simulates one scenario file and writes its outputs into `out_dir`; returns the metrics.

    Raises InputError (a FieldError for a field) before anything is written if the
    scenario, `--duration` or `out_dir` is refused; an earlier run in `out_dir` is replaced
    only with `overwrite`. A run that fails or is interrupted is still written, and its
    metrics' `status` says so. `progress` receives one line per stage.
    """
    scenario, locations = load_scenario_located(path, overrides)
    changes = shorten(scenario, duration_s) if duration_s is not None else []
    with locations.blaming():
        built = make_diagram(scenario)
    folder = OutputFolder(out_dir, overwrite)
    for change in changes:
        progress(f"--duration {duration_s:g}: {change}")
    with folder.staging() as stage:
        if graphviz:
            (stage / "diagram.dot").write_text(built[0].GetGraphvizString(max_depth=1))
        progress(f"simulating {scenario.duration_s:g} s")
        try:
            log, _ = simulate(scenario, built=built)
            status = log.status
        except RunStopped as stopped:
            log, status = None, stopped.status
        progress(f"writing {Path(out_dir)}/ ({status.state})")
        return write_run(stage, scenario, log, status, extras=(write_plots, write_replay))
