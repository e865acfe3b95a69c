"""Sweeps and Monte Carlo campaigns: plan the runs of a sweep file, run them on the engine,
stream one row per run to disk, and skip what an earlier attempt already did.

The unit of work is one scenario as YAML text in, one row out: the run's id, seed and
parameters, its `status` and every scalar metric (`run_scenario_row`). Rows arrive in
batches (`SweepConfig.batch_size` runs per task) and are appended to
`results.jsonl` as they come, so a crash loses nothing already done; a rerun into the
same folder runs only what is missing, and `results.parquet` is rewritten at the end.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from nsimp_drake.experiments.collision_draws import draw_force_pulse, link_surfaces
from nsimp_drake.experiments.comparison import load_comparison, make_run_scenario
from nsimp_drake.experiments.engine import run_batches
from nsimp_drake.experiments.metrics import compute_metrics
from nsimp_drake.experiments.run_status import RunStatus
from nsimp_drake.experiments.scenario import Scenario, load_scenario
from nsimp_drake.experiments.simulation import simulate
from nsimp_drake.experiments.sweep_config import (
    Grid,
    RandomCollisions,
    SweepBase,
    SweepConfig,
)
from nsimp_drake.experiments.sweep_results import ResultsStore
from nsimp_drake.validation import FieldError

__all__ = ["SweepRun", "plan_runs", "run_scenario_row", "run_sweep", "set_field"]


@dataclass(frozen=True)
class SweepRun:
    """One planned run: its id, seed (random runs), parameters and scenario."""

    run_id: str
    seed: int | None
    params: dict[str, Any]  # flat: name -> number or text
    scenario: Scenario

    def scenario_yaml(self) -> str:
        """The scenario as YAML text (its round trip through yaml_load_typed is exact)."""
        return yaml_dump_typed(self.scenario, schema=Scenario)


def _base_scenario(base: SweepBase, base_dir: Path) -> Scenario:
    if base.scenario:
        scenario = load_scenario(base_dir / base.scenario)
    else:
        comparison = load_comparison(base_dir / base.comparison)
        variants = {v.name: v for v in comparison.variants}
        conditions = {c.name: c for c in comparison.conditions}
        for name, table, kind in ((base.variant, variants, "variant"),
                                  (base.condition, conditions, "condition")):
            if name not in table:
                raise FieldError(f"bases.{kind}", f"one of {sorted(table)}", name)
        scenario = make_run_scenario(comparison, base_dir / Path(base.comparison).parent,
                                     conditions[base.condition], variants[base.variant],
                                     base.task)
    if base.duration_s > 0.0:
        scenario.duration_s = base.duration_s
        scenario.metrics_start_s = min(scenario.metrics_start_s, 0.5 * base.duration_s)
    return scenario.resolved()  # the arm's own posture, links and gains, written out


def _label(base: SweepBase) -> str:
    if base.label:
        return base.label
    return Path(base.scenario).stem if base.scenario else f"{base.variant}-{base.task}"


def set_field(scenario: Scenario, path: str, value) -> None:
    """Sets the scenario field at the YAML path `path` (a.b.c) to `value`.

    A number given for a list field (a gain diagonal) becomes a one-entry list, which
    means that value on every joint. Raises FieldError for a path that names no field.
    """
    *parents, last = path.split(".")
    target = scenario
    for name in parents:
        if not dataclasses.is_dataclass(target) or not hasattr(target, name):
            raise FieldError(f"runs.axes.field {path!r}", "a scenario field's YAML path", name)
        target = getattr(target, name)
    if not dataclasses.is_dataclass(target) or not hasattr(target, last):
        raise FieldError(f"runs.axes.field {path!r}", "a scenario field's YAML path", last)
    if isinstance(getattr(target, last), list) and not isinstance(value, list):
        value = [value]
    setattr(target, last, value)


def _grid_runs(config: SweepConfig, bases: list[tuple[str, Scenario]]) -> list[SweepRun]:
    grid: Grid = config.runs
    runs = []
    for label, base in bases:
        for index, combination in enumerate(np.ndindex(*[len(a.levels()) for a in grid.axes])):
            scenario = copy.deepcopy(base)
            params = {"base": label}
            for axis, level in zip(grid.axes, combination):
                value = axis.levels()[level]
                set_field(scenario, axis.field, value)
                params[axis.field] = value
            scenario.name = f"{config.name} {label} #{index}"
            runs.append(SweepRun(f"{label}-{index:04d}", None, params, scenario))
    return runs


def _random_runs(config: SweepConfig, bases: list[tuple[str, Scenario]]) -> list[SweepRun]:
    draws: RandomCollisions = config.runs
    surfaces = {label: link_surfaces(scenario, draws.bodies) for label, scenario in bases}
    runs = []
    for k in range(draws.count):
        label, base = bases[k % len(bases)]
        seed = draws.seed + k
        rng = np.random.default_rng(seed)
        scenario = copy.deepcopy(base)
        pulse = draw_force_pulse(surfaces[label], rng, force_N=tuple(draws.force_N),
                                 duration_s=tuple(draws.duration_s), start_s=tuple(draws.start_s),
                                 cone_deg=draws.cone_deg)
        scenario.disturbances = [pulse]
        scenario.plant.payload.mass_kg = float(rng.uniform(*draws.payload_kg))
        effects = scenario.plant_effects
        if draws.draw_plant_seeds:
            effects.mass_perturbation.seed = int(rng.integers(2**32))
            effects.noise.seed = int(rng.integers(2**32))
        scenario.name = f"{config.name} {label} seed {seed}"
        params = {"base": label, "body": pulse.body,
                  **{f"p_BoBq_B_{axis}": v for axis, v in zip("xyz", pulse.p_BoBq_B)},
                  **{f"force_W_{axis}": v for axis, v in zip("xyz", pulse.force_W)},
                  "force_N": float(np.linalg.norm(pulse.force_W)),
                  "collision_start_s": pulse.start_s, "collision_duration_s": pulse.duration_s,
                  "payload_kg": scenario.plant.payload.mass_kg,
                  "mass_perturbation_seed": effects.mass_perturbation.seed,
                  "noise_seed": effects.noise.seed}
        runs.append(SweepRun(f"{config.name}-{seed:06d}", seed, params, scenario))
    return runs


def plan_runs(config: SweepConfig, sweep_path: str | Path) -> list[SweepRun]:
    """Every run of the sweep, each scenario validated (FieldError before anything runs)."""
    base_dir = Path(sweep_path).parent
    bases = [(_label(base), _base_scenario(base, base_dir)) for base in config.bases]
    labels = [label for label, _ in bases]
    if len(set(labels)) != len(labels):
        raise FieldError("bases", "bases with distinct labels", labels)
    plan = _random_runs if isinstance(config.runs, RandomCollisions) else _grid_runs
    runs = plan(config, bases)
    for run in runs:
        run.scenario.validate()
        for disturbance in run.scenario.disturbances:
            if disturbance.start_s >= run.scenario.duration_s:
                raise FieldError("runs.start_s", f"a range within the run's {run.scenario.duration_s} s",
                                 disturbance.start_s)
    return runs


def _scalar(value) -> bool:
    return value is None or isinstance(value, (bool, int, float, str))


def run_scenario_row(scenario_yaml: str) -> dict[str, Any]:
    """Simulates one scenario (YAML text) and returns its status and scalar metrics.

    A run that raises is a row with status `failed` and the exception as its reason, so
    that one bad run never stops a campaign.
    """
    start = time.perf_counter()
    scenario = yaml_load_typed(schema=Scenario, data=scenario_yaml)
    try:
        log, _ = simulate(scenario)
        metrics = compute_metrics(log, min(scenario.metrics_start_s, float(log.t[-1])))
    except Exception as error:  # noqa: BLE001 - the row records it
        reason = f"{type(error).__name__}: {error}".splitlines()[0][:300]
        metrics = RunStatus("failed", reason).as_metrics()
    row = {key: value for key, value in metrics.items() if _scalar(value)}
    row["run_wall_time_s"] = time.perf_counter() - start
    for key, value in row.items():
        if isinstance(value, float) and not math.isfinite(value):
            row[key] = None
    return row


def run_sweep_batch(batch: list[tuple[str, int | None, dict, str]]) -> list[dict[str, Any]]:
    """The engine's task: the rows of a batch of (run_id, seed, params, scenario YAML)."""
    return [{"run_id": run_id, "seed": seed, **params, **run_scenario_row(text)}
            for run_id, seed, params, text in batch]


def run_sweep(path: str | Path, out_dir: str | Path, *, workers: int | None = None,
              scheduler: str | None = None, limit: int | None = None,
              on_rows: Callable[[list[dict]], None] | None = None,
              on_plan: Callable[[int, int], None] | None = None,
              ) -> tuple[SweepConfig, list[SweepRun], ResultsStore]:
    """Runs the sweep file at `path` into `out_dir`; returns its config, plan and results.

    `limit` runs at most that many of the runs not yet done (in plan order). `on_rows`
    is called with each batch of rows as it arrives, and `on_plan(total, to_run)` once the
    plan is known (e.g. for a progress bar).
    """
    from nsimp_drake.experiments.sweep_config import load_sweep

    config = load_sweep(path)
    runs = plan_runs(config, path)
    store = ResultsStore.open(out_dir, [run.run_id for run in runs], Path(path).read_text())
    todo = [run for run in runs if run.run_id not in store.done]
    if limit is not None:
        todo = todo[:limit]
    if on_plan is not None:
        on_plan(len(runs), len(todo))
    items = [(run.run_id, run.seed, run.params, run.scenario_yaml()) for run in todo]
    batches = [items[i:i + config.batch_size] for i in range(0, len(items), config.batch_size)]
    for rows in run_batches(run_sweep_batch, batches,
                            workers=config.workers if workers is None else workers,
                            scheduler=scheduler):
        store.append(rows)
        if on_rows is not None:
            on_rows(rows)
    store.write_parquet()
    return config, runs, store
