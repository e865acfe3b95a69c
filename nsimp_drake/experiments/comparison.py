"""Runs every controller variant on the same tasks in each plant condition, and tabulates them.

A comparison file (e.g. `diagrams/seed_comparison.yaml`) names three tasks (the article's
tracking task, a collision while holding still, and a pure null-space push), the controller
variants and the plant conditions, and optionally the arm every run uses (`arm:`, e.g.
`!ArmPreset {name: ...}`; without it each task file's own arm). Every (condition,
variant) pair runs every task; the tables (`comparison_tables`) put the article's
published figures beside ours.
"""

# No `from __future__ import annotations`: yaml_load_typed reads real annotation types.
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from nsimp_drake.arms.config import ArmConfig, with_model_relative_to
from nsimp_drake.arms.payload import PayloadConfig
from nsimp_drake.controllers.configs import (
    ControllerConfig,
    JointInverseDynamicsConfig,
    JointPidConfig,
    NullSpaceImpedanceConfig,
)
from nsimp_drake.experiments.comparison_tables import RUN_KINDS, write_tables
from nsimp_drake.experiments.diagram import check_scenario
from nsimp_drake.experiments.engine import STOP_GRACE_S, run_batches
from nsimp_drake.experiments.interrupts import (
    Interrupted,
    pending_signal,
    stop_file_watched,
    stopping_with,
)
from nsimp_drake.experiments.run_log import RunLog
from nsimp_drake.experiments.run_output import OutputFolder, write_run
from nsimp_drake.experiments.run_status import RunStatus, RunStopped, one_line
from nsimp_drake.experiments.scenario import Scenario, load_scenario_located, shorten
from nsimp_drake.experiments.simulation import simulate
from nsimp_drake.experiments.yaml_input import YamlLocations, load_typed, read_text_file
from nsimp_drake.plant.effects_config import PlantEffectsConfig
from nsimp_drake.validation import (
    FieldError,
    check_integer,
    check_name,
    check_number,
    field_path,
)

ReplayWriter = Callable[[RunLog, Scenario, Path], Any]
"""Writes a replay of one run into its folder: (log, scenario, run folder)."""


@dataclass
class Variant:
    """One controller to compare."""

    # Short identifier, used in file names.
    name: str = "nsimp"
    # Column label in tables and legends.
    label: str = "null-space impedance"
    # The controller, e.g. `!JointPidConfig {}`.
    controller: ControllerConfig = field(default_factory=NullSpaceImpedanceConfig)


@dataclass
class Condition:
    """A plant condition: the payload the controller does not know, and the plant effects."""

    # Short identifier, used in file names.
    name: str = "nominal"
    # Payload on the simulated flange, unknown to every controller's model.
    payload: PayloadConfig = field(default_factory=PayloadConfig)
    # Mass errors, friction, torque limits, delay and noise.
    plant_effects: PlantEffectsConfig = field(default_factory=PlantEffectsConfig)


@dataclass
class ComparisonConfig:
    """The comparison: tasks, variants, conditions."""

    # Title of tables and plots.
    name: str = "seed_comparison"
    # The arm of every run (its task files must then leave q0 and the like to the arm, or
    # give values valid for it); null keeps each task file's own arm.
    arm: Optional[ArmConfig] = None
    # Tracking scenario file, relative to the comparison file (the article's task).
    tracking_scenario: str = "seed_benchmark.yaml"
    # Simulated time of the tracking runs [s]; the trajectory ends with a hold.
    tracking_duration_s: float = 25.5
    # Collision scenario file, relative to the comparison file (hold still, then a hit).
    collision_scenario: str = "collision.yaml"
    # Null-space push scenario file, relative to the comparison file.
    push_scenario: str = "nullspace_push.yaml"
    # The controllers.
    variants: list[Variant] = field(default_factory=list)
    # The plant conditions.
    conditions: list[Condition] = field(default_factory=list)
    # Parallel worker processes.
    workers: int = 2

    def validate(self) -> None:
        """Raises FieldError naming the field when a value is out of range."""
        if not self.variants:
            raise FieldError("variants", "a list of at least one controller", self.variants)
        if not self.conditions:
            raise FieldError("conditions", "a list of at least one plant condition",
                             self.conditions)
        for kind, items in (("variants", self.variants), ("conditions", self.conditions)):
            names = [item.name for item in items]
            for i, name in enumerate(names):  # each becomes a folder under --out
                check_name(field_path(field_path(kind, i), "name"), name)
            if len(set(names)) != len(names):
                raise FieldError(kind, "a list with distinct names", names)
        check_integer("workers", self.workers, 1)
        check_number("tracking_duration_s", self.tracking_duration_s, 0.0, low_open=True, unit="s")


def load_comparison_located(path: str | Path) -> tuple[ComparisonConfig, YamlLocations]:
    """Reads and validates a comparison file (unknown keys are an error), and where each of
    its fields was written; FieldError naming the file, line and field otherwise."""
    locations = YamlLocations(str(path))
    config = load_typed(ComparisonConfig, read_text_file(path, "comparison"), str(path),
                        locations=locations)
    if config.arm is not None:
        config.arm = with_model_relative_to(config.arm, Path(path).parent)
    with locations.blaming():
        config.validate()
    return config, locations


def load_comparison(path: str | Path) -> ComparisonConfig:
    """Reads a comparison file (unknown keys are an error) and validates it."""
    return load_comparison_located(path)[0]


TASK_FILE_FIELDS = {"tracking": "tracking_scenario", "collision": "collision_scenario",
                    "push": "push_scenario"}


def make_run_scenario(config: ComparisonConfig, base_dir: Path, condition: Condition,
                      variant: Variant, kind: str, duration_s: float | None = None) -> Scenario:
    """The scenario of one run: the task file with the variant's controller and the condition."""
    return _run_scenario(config, base_dir, condition, variant, kind, duration_s)[0]


def _run_scenario(config: ComparisonConfig, base_dir: Path, condition: Condition, variant: Variant,
                  kind: str, duration_s: float | None) -> tuple[Scenario, YamlLocations]:
    """make_run_scenario, and where the task file wrote each field."""
    field = TASK_FILE_FIELDS[kind]
    scenario, locations = load_scenario_located(base_dir / getattr(config, field), argument=field)
    scenario.name = f"{config.name}: {variant.label}, {condition.name}, {kind}"
    if config.arm is not None:
        scenario.arm = config.arm
    scenario.controller = variant.controller
    scenario.plant.payload = condition.payload
    scenario.plant_effects = condition.plant_effects
    if kind == "tracking":
        scenario.duration_s = config.tracking_duration_s
    if duration_s is not None:
        shorten(scenario, duration_s)
    return scenario, locations


def _check_run(scenario: Scenario, task_locations: YamlLocations, comparison: YamlLocations,
               condition_index: int, variant_index: int) -> None:
    """check_scenario, blaming a refusal on the field of the comparison file or the task file
    that wrote it."""
    from_comparison = {"controller": f"variants[{variant_index}].controller",
                       "plant.payload": f"conditions[{condition_index}].payload",
                       "plant_effects": f"conditions[{condition_index}].plant_effects"}
    try:
        check_scenario(scenario)
    except FieldError as error:
        for prefix, where in from_comparison.items():
            if error.path == prefix or error.path.startswith((prefix + ".", prefix + "[")):
                path = where + error.path[len(prefix):]
                raise FieldError(path, error.allowed, error.value, error.note,
                                 comparison.locate(path)) from error
        raise error.located(task_locations.locate(error.path)) from error


STOP_FILE_NAME = ".stop"
"""Written into the staged comparison on SIGINT or SIGTERM (holding the signal's name), so
that every worker, local or on a cluster, stops its run; see `experiments.interrupts`."""


def _run_one(job: tuple) -> tuple[str, str, str, dict[str, Any], float]:
    scenario_yaml, run_dir, condition_name, variant_name, kind, replay_writer, stop_file = job
    start = time.perf_counter()
    scenario = yaml_load_typed(schema=Scenario, data=scenario_yaml)
    with stop_file_watched(Path(stop_file)):
        name = pending_signal()
        try:
            if name is not None:  # the comparison was interrupted before this run started
                raise RunStopped(RunStatus("interrupted", f"not started: {name}", signal=name))
            log, _ = simulate(scenario)
            status = log.status
        except RunStopped as stopped:
            log, status = None, stopped.status
        except Exception as error:  # noqa: BLE001 - a failed run still gets its folder and status
            log, status = None, RunStatus("failed", one_line(error))
        metrics = write_run(Path(run_dir), scenario, log, status,
                            extras=() if replay_writer is None else (replay_writer,))
    return condition_name, variant_name, kind, metrics, time.perf_counter() - start


def _joint_space_spread(task_runs: list[tuple]) -> list[tuple]:
    """One task's runs in the order to start them: its first joint-space baseline, then every
    run that needs no joint reference, then the other baselines. The baselines of a task
    share one differential-IK reference (`joint_reference_cache`), and two of them started
    together would each compute it; this way the first computes and stores it while the
    others wait their turn."""
    baselines, rest = [], []
    for run in task_runs:
        joint_space = isinstance(run[0].controller, (JointPidConfig, JointInverseDynamicsConfig))
        (baselines if joint_space else rest).append(run)
    return baselines[:1] + rest + baselines[1:]


def run_comparison(path: str | Path, out_dir: str | Path, duration_s: float | None = None,
                   workers: int | None = None, replay_writer: ReplayWriter | None = None,
                   progress=print, scheduler: str | None = None, *, overwrite: bool = False,
                   extras: Sequence[Callable[[Path, dict], Any]] = ()) -> dict:
    """Runs every (condition, variant, task) of the comparison file; writes results and tables.

    Every run's scenario and `out_dir` are checked before anything is written (FieldError).
    Per run, `out_dir/<condition>/<variant>/<task>/` gets scenario.yaml, log.npz and
    metrics.json (with the run's `status`); for the tracking runs `replay_writer(log,
    scenario, run_dir)`, if given, adds a replay. The runs go to the project's engine
    (`experiments.engine`): `workers` local processes (default: the file's; 0 runs in this
    process) or the Dask cluster at `scheduler`, which must share `out_dir`'s file system.
    `replay_writer` runs there too, so it must be a module-level function (picklable).
    `extras(folder, results)` (e.g. plots) run last, in this process. Everything is staged
    beside `out_dir` and moved into place at the end, replacing an earlier comparison only
    with `overwrite`. On SIGINT or SIGTERM the running runs stop and save what they have
    (through a stop file in the staged folder, which every worker sees), the rest are
    marked not started, and the tables are still written.
    Returns {condition: {variant: {task: metrics}}}.
    """
    path = Path(path)
    config, locations = load_comparison_located(path)
    count = workers if workers is not None else config.workers
    check_integer("--workers" if workers is not None else "workers", count, 0 if workers
                  is not None else 1)
    runs = []
    # The long tracking runs first, so that the short ones fill in the end of the job.
    for kind in sorted(RUN_KINDS, key=lambda kind: kind != "tracking"):
        task_runs = []
        for j, condition in enumerate(config.conditions):
            for i, variant in enumerate(config.variants):
                with locations.blaming():  # a task file that cannot be read: its field
                    scenario, task_locations = _run_scenario(config, path.parent, condition,
                                                             variant, kind, duration_s)
                _check_run(scenario, task_locations, locations, j, i)
                task_runs.append((scenario, condition.name, variant.name, kind))
        runs += _joint_space_spread(task_runs)
    folder = OutputFolder(out_dir, overwrite)
    results: dict = {c.name: {v.name: {} for v in config.variants} for c in config.conditions}
    with folder.staging() as stage, stopping_with(stage / STOP_FILE_NAME):
        jobs = [(yaml_dump_typed(scenario, schema=Scenario),
                 str(stage / condition_name / variant_name / kind), condition_name, variant_name,
                 kind, replay_writer if kind == "tracking" else None, str(stage / STOP_FILE_NAME))
                for scenario, condition_name, variant_name, kind in runs]
        start = time.perf_counter()
        count = min(count, len(jobs))
        progress(f"{len(jobs)} runs on " + (scheduler or f"{count} worker(s)" if count else
                                             "this process"))
        try:
            for condition_name, variant_name, kind, metrics, seconds in run_batches(
                    _run_one, jobs, workers=count, scheduler=scheduler):
                results[condition_name][variant_name][kind] = metrics
                error = metrics["rms_position_error_m"]
                progress(f"[{time.perf_counter() - start:6.1f} s] {condition_name:>10} "
                         f"{variant_name:>22} {kind:>8}: {seconds:5.1f} s, RMS error "
                         + ("n/a" if error is None else f"{1e3 * error:.3f} mm")
                         + ("" if metrics["status"] == "completed" else f" ({metrics['status']})"))
        except Interrupted as interrupt:  # runs whose workers never answered the stop
            lost = RunStatus("interrupted", f"lost: no answer from its worker {STOP_GRACE_S:g} s "
                             f"after {interrupt.signal_name}", signal=interrupt.signal_name)
            for (scenario, condition_name, variant_name, kind), job in zip(runs, jobs):
                if kind not in results[condition_name][variant_name]:
                    results[condition_name][variant_name][kind] = write_run(
                        Path(job[1]), scenario, None, lost)
        (stage / STOP_FILE_NAME).unlink(missing_ok=True)
        write_tables(config, results, stage)
        for extra in extras:
            extra(stage, results)
    return results


def run_statuses(results: dict) -> list[RunStatus]:
    """The RunStatus of every run in `results`."""
    return [RunStatus.from_metrics(metrics) for variants in results.values()
            for tasks in variants.values() for metrics in tasks.values()]
