"""How long one control tick takes: our law, its LeafSystem, Drake's C++ controller, the floor.

Everything is measured in one process, on the same states: the inputs our controller
received at its ticks in a closed-loop run of a scenario (by default the seed benchmark),
recorded by `benchmark_recording.record_law_inputs`. `tick_benchmark` times each kind of
tick of `benchmark_ticks.TICK_KINDS` on them (that module says what each one times).

Inputs are set outside the timed region. The garbage collector is off while timing, as
`timeit` does. Figures are medians, p90 and p99 in µs, over `rounds` passes over the
states; each round times every kind over all states in turn, so that a burst of load
elsewhere on the machine hits every kind alike. A warm-up pass is not counted.
"""

from __future__ import annotations

import gc
import time
from collections.abc import Callable

import numpy as np

from nsimp_drake.experiments.benchmark_recording import Recording
from nsimp_drake.experiments.benchmark_ticks import TICK_KINDS, make_timers

__all__ = ["CLOCKS", "format_tick_table", "percentiles", "tick_benchmark", "time_kinds"]

CLOCKS = {"wall": time.perf_counter_ns, "cpu": time.thread_time_ns}
"""`wall`: elapsed time; `cpu`: this thread's CPU time, which leaves out the time other
processes hold the core (steadier on a shared machine; each read costs ~0.4 µs, not ~0.1)."""


def percentiles(samples_ns: list[int]) -> dict[str, float]:
    """Median, p90 and p99 [µs] of durations in ns."""
    median, p90, p99 = np.percentile(np.asarray(samples_ns, float) * 1e-3, [50, 90, 99])
    return {"median": float(median), "p90": float(p90), "p99": float(p99)}


def time_kinds(timers: dict[str, Callable[[Callable[[], int]], list[int]]], rounds: int,
               now: Callable[[], int]) -> dict[str, list[int]]:
    """Runs each `timers[kind](now)` (one pass over its states, durations in ns) `rounds` times.

    One uncounted warm-up pass first; the garbage collector is off while timing; each
    round runs every kind in turn.
    """
    for timer in timers.values():
        timer(now)
    samples = {kind: [] for kind in timers}
    collecting = gc.isenabled()
    gc.disable()
    try:
        for _ in range(rounds):
            for kind, timer in timers.items():
                samples[kind] += timer(now)
    finally:
        if collecting:
            gc.enable()
    return samples


def tick_benchmark(recording: Recording, rounds: int = 3, clock: str = "wall") -> dict:
    """Times each kind of tick on the recorded states; keys `<kind>_tick_us` hold median,
    p90, p99 [µs].

    Also `ratio_<kind>_to_drake` (of medians, against `drake_inverse_dynamics`),
    `ratio_leaf_with_sources_to_joint_inverse_dynamics_diagram`, `p99_over_median` per
    kind, `min_of_rounds_tick_us` (per kind, the percentiles over the states of each
    state's fastest round), and how it was measured (`states`, `rounds`, `clock`, n, m,
    the estimator).
    """
    law = recording.controller.law
    samples = time_kinds(make_timers(recording), rounds, CLOCKS[clock])
    result = {"states": len(recording.inputs), "rounds": rounds, "clock": clock, "n": law.n,
              "m": law.m, "estimator": law.estimator}
    for kind in TICK_KINDS:
        result[f"{kind}_tick_us"] = percentiles(samples[kind])
    drake = result["drake_inverse_dynamics_tick_us"]["median"]
    for kind in TICK_KINDS:
        if kind != "drake_inverse_dynamics":
            result[f"ratio_{kind}_to_drake"] = result[f"{kind}_tick_us"]["median"] / drake
    result["ratio_leaf_with_sources_to_joint_inverse_dynamics_diagram"] = (
        result["leaf_with_sources_tick_us"]["median"]
        / result["joint_inverse_dynamics_diagram_tick_us"]["median"])
    result["p99_over_median"] = {
        kind: result[f"{kind}_tick_us"]["p99"] / result[f"{kind}_tick_us"]["median"]
        for kind in TICK_KINDS}
    # Per state, the fastest of the rounds: what is left when other processes did not get in
    # the way (the spread the code itself has over the states).
    result["min_of_rounds_tick_us"] = {
        kind: percentiles(np.reshape(samples[kind], (rounds, -1)).min(axis=0))
        for kind in TICK_KINDS}
    return result


def format_tick_table(result: dict, other: dict | None = None) -> str:
    """A Markdown table of `tick_benchmark`'s result; with `other` (the same on another
    clock), a column of its medians."""
    title = (f"{result['states']} states × {result['rounds']} rounds, {result['clock']} clock, "
             f"n = {result['n']}, m = {result['m']}, estimator {result['estimator']}")
    extra = "" if other is None else f" median, {other['clock']} clock [µs] |"
    lines = [title, "",
             "| tick | median [µs] | p90 [µs] | p99 [µs] | median / Drake IDC | p99 / median |"
             " p99 / median, fastest round per state |" + extra,
             "|---|---|---|---|---|---|---|" + ("---|" if other else "")]
    drake = result["drake_inverse_dynamics_tick_us"]["median"]
    for kind in TICK_KINDS:
        figures, fastest = result[f"{kind}_tick_us"], result["min_of_rounds_tick_us"][kind]
        line = (f"| {kind} | {figures['median']:.1f} | {figures['p90']:.1f} | "
                f"{figures['p99']:.1f} | {figures['median'] / drake:.2f} | "
                f"{result['p99_over_median'][kind]:.2f} | "
                f"{fastest['p99'] / fastest['median']:.2f} |")
        if other is not None:
            line += f" {other[f'{kind}_tick_us']['median']:.1f} |"
        lines.append(line)
    return "\n".join(lines)
