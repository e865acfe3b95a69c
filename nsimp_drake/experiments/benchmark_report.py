"""The whole benchmark behind `nsimp-drake bench`, in one process: ticks, realtime, scaling.

`run_benchmark` measures, in this order:

1. the realtime factor of the scenario (the seed benchmark by default) with its own
   controller and with the joint inverse-dynamics baseline in its place, each run by
   `simulate` as `nsimp-drake run` does: simulated time over the wall-clock time of
   `Simulator.Initialize` + `AdvanceTo`, exactly as `metrics.json` defines it (building
   the diagram, including the baseline's joint reference, and collecting the log are
   outside); and the simulated time over this process's CPU time between the first and
   the last step (a monitor reads the clock at each step), which leaves out the time
   other processes hold a core. The pair runs `realtime_runs` times, ours then the
   baseline in turn, and the figures are the medians (every run is kept too), since a
   shared machine's speed drifts from one run to the next;
2. the controller's inputs along a run of the scenario (`record_law_inputs`), then every
   kind of tick on those states (`tick_benchmark`), with the wall clock and with the CPU
   clock (the primary clock's figures at the top level, the other's under `<clock>_clock`);
3. the law's tick on synthetic chains of 7 to 20 joints (`benchmark_scaling`).

It also keeps the load averages before and after, and the versions it ran on.
"""

from __future__ import annotations

import dataclasses
import importlib.metadata
import json
import os
import platform
import statistics
import time
from pathlib import Path

from nsimp_drake.controllers.configs import JointInverseDynamicsConfig
from nsimp_drake.experiments.benchmark import format_tick_table, tick_benchmark
from nsimp_drake.experiments.benchmark_recording import record_law_inputs
from nsimp_drake.experiments.benchmark_scaling import SCALING_JOINTS, scaling_benchmark
from nsimp_drake.experiments.scenario import Scenario, load_scenario
from nsimp_drake.experiments.simulation import simulate
from nsimp_drake.validation import check_integer

__all__ = ["format_benchmark_table", "realtime_factors", "run_benchmark", "write_benchmark_json"]

QUICK_DURATION_S = 7.0  # through the seed benchmark's collision at 6 s


class _CpuClock:
    """A Simulator monitor that keeps this process's CPU time at the first and the last step."""

    def __init__(self):
        self.first = self.last = None

    def __call__(self, context) -> None:
        self.last = time.process_time()
        if self.first is None:
            self.first = self.last


def realtime_factors(scenario: Scenario, runs: int = 1) -> dict:
    """`realtime_factor` and `realtime_factor_cpu`, each {ours, joint_inverse_dynamics}: the
    medians of `runs` pairs of runs; `realtime_factor_runs` keeps each run's wall-clock one."""
    names = ("ours", "joint_inverse_dynamics")
    wall, cpu = ({name: [] for name in names} for _ in range(2))
    for _ in range(runs):
        for name, controller in zip(names, (scenario.controller, JointInverseDynamicsConfig())):
            run = dataclasses.replace(scenario, controller=controller)
            clock = _CpuClock()
            log, _ = simulate(run, monitors=[clock])
            if not log.status.completed:
                raise RuntimeError(f"the {name} run of {scenario.name} {log.status.state}: "
                                   f"{log.status.reason}")
            steps = len(log.t) - 1  # the clock saw the steps between the first sample and the last
            wall[name].append(run.duration_s / log.wall_time_s)
            cpu[name].append(steps * run.controller.period_s / (clock.last - clock.first))
    median_wall = {name: statistics.median(values) for name, values in wall.items()}
    median_cpu = {name: statistics.median(values) for name, values in cpu.items()}
    return {"realtime_factor": median_wall, "realtime_factor_cpu": median_cpu,
            "realtime_factor_ratio": median_wall["joint_inverse_dynamics"] / median_wall["ours"],
            "realtime_factor_runs": wall, "realtime_duration_s": scenario.duration_s}


def run_benchmark(scenario_path: str | Path = "diagrams/seed_benchmark.yaml",
                  overrides: str | None = None, quick: bool = False, every: int | None = None,
                  rounds: int = 3, clock: str = "wall", scaling_joints=SCALING_JOINTS,
                  progress=print, realtime_runs: int | None = None) -> dict:
    """Everything of the module docstring, as one dict (the content of benchmark.json).

    `quick` shortens the runs to 7 s, keeps every 5th tick, times fewer chain states and
    runs the realtime pair once; otherwise the whole scenario, every `every`-th tick
    (default 10), and `realtime_runs` pairs (default 3). FieldError (naming the option) for
    a count below 1.
    """
    every = check_integer("--every", every, 1) if every is not None else (5 if quick else 10)
    rounds = check_integer("--rounds", rounds, 1)
    realtime_runs = (check_integer("--realtime-runs", realtime_runs, 1)
                     if realtime_runs is not None else (1 if quick else 3))
    scenario = load_scenario(scenario_path, overrides)
    if quick:
        scenario = dataclasses.replace(scenario, duration_s=min(QUICK_DURATION_S,
                                                                scenario.duration_s))
    result = {"scenario": str(scenario_path), "overrides": overrides, "quick": quick,
              "load_average_before": list(os.getloadavg()), "platform": _platform()}
    progress(f"realtime factors: {scenario.duration_s:g} s of {scenario_path}, ours and joint "
             f"inverse dynamics, {realtime_runs} time(s) each")
    result |= realtime_factors(scenario, realtime_runs)
    progress("recording the controller's inputs along a run")
    recording = record_law_inputs(scenario, every)
    other = "cpu" if clock == "wall" else "wall"
    progress(f"timing {len(recording.inputs)} states × {rounds} rounds, {clock} clock")
    result |= tick_benchmark(recording, rounds, clock)
    progress(f"timing them again, {other} clock")
    result[f"{other}_clock"] = tick_benchmark(recording, rounds, other)
    progress(f"scaling: chains of {', '.join(map(str, scaling_joints))} joints")
    result |= scaling_benchmark(scaling_joints, 50 if quick else 200, rounds, clock)
    result["load_average_after"] = list(os.getloadavg())
    return result


def _platform() -> dict:
    versions = {name: importlib.metadata.version(name) for name in ("drake", "numpy")}
    return {"python": platform.python_version(), "machine": platform.machine(),
            "cpus": os.cpu_count(), **versions}


def write_benchmark_json(result: dict, out_dir: str | Path) -> Path:
    """Writes `benchmark.json` into `out_dir` (created); returns its path."""
    path = Path(out_dir) / "benchmark.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(result, indent=2) + "\n")
    return path


def format_benchmark_table(result: dict) -> str:
    """The benchmark as Markdown: the tick table, the realtime factors, the scaling."""
    other = "cpu" if result["clock"] == "wall" else "wall"
    wall, cpu = result["realtime_factor"], result["realtime_factor_cpu"]
    rows = result["scaling"]
    runs = len(result["realtime_factor_runs"]["ours"])
    lines = [format_tick_table(result, result[f"{other}_clock"]), "",
             "| realtime factor of the run" + (f" (median of {runs})" if runs > 1 else "")
             + " | ours | joint inverse dynamics | ratio |",
             "|---|---|---|---|",
             (f"| wall clock (as metrics.json) | {wall['ours']:.2f} | "
              f"{wall['joint_inverse_dynamics']:.2f} | {result['realtime_factor_ratio']:.2f} |"),
             (f"| CPU time of this process | {cpu['ours']:.2f} | "
              f"{cpu['joint_inverse_dynamics']:.2f} | "
              f"{cpu['joint_inverse_dynamics'] / cpu['ours']:.2f} |"), "",
             "| joints n | " + " | ".join(str(row["n"]) for row in rows) + " |",
             "|---|" + "---|" * len(rows),
             "| law median [µs] | " + " | ".join(f"{row['median_us']:.0f}" for row in rows) + " |",
             "",
             (f"Scaling exponent (median ∝ n^b): b = {result['scaling_exponent']:.2f} for n = "
              f"{rows[0]['n']} to {rows[-1]['n']}"
              + ("" if result["scaling_exponent_r_above_1"] is None else
                 f", {result['scaling_exponent_r_above_1']:.2f} over n > 7 alone (r > 1)")
              + ". Load "
              f"average {result['load_average_before'][0]:.2f} before, "
              f"{result['load_average_after'][0]:.2f} after "
              f"({result['platform']['cpus']} cores).")]
    return "\n".join(lines)
