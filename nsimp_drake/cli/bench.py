"""`nsimp-drake bench`: the speed benchmark (ticks, realtime factors, scaling with n).

A benchmark to run by hand, not a test: it prints figures and never asserts them. All of
it runs in this one process (see `nsimp_drake.experiments.benchmark_report`); it takes
about two minutes on 2 cores (`--quick`: about 20 s).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from nsimp_drake.experiments.benchmark import CLOCKS
from nsimp_drake.experiments.benchmark_report import (
    format_benchmark_table,
    run_benchmark,
    write_benchmark_json,
)
from nsimp_drake.experiments.run_output import OutputFolder
from nsimp_drake.viz.benchmark_plots import plot_benchmark

__all__ = ["add_bench_arguments", "run_bench_from_args"]


def add_bench_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of `nsimp-drake bench` (`scripts/benchmark.py` runs the same command)."""
    parser.add_argument("scenario", nargs="?", type=Path,
                        default=Path("diagrams/seed_benchmark.yaml"),
                        help="scenario whose run gives the states (default: the seed benchmark)")
    parser.add_argument("--out", type=Path, required=True,
                        help="output folder: benchmark.json, benchmark.md, benchmark.png")
    parser.add_argument("--overwrite", action="store_true",
                        help="replace an earlier benchmark in --out (wholly)")
    parser.add_argument("--set", dest="overrides", default=None, help="YAML overrides of the scenario")
    parser.add_argument("--quick", action="store_true",
                        help="7 s runs (through the collision at 6 s), every 5th tick, fewer chain states")
    parser.add_argument("--every", type=int, default=None, help="keep every k-th tick (default 10)")
    parser.add_argument("--rounds", type=int, default=3, help="passes over the states per kind")
    parser.add_argument("--realtime-runs", type=int, default=None,
                        help="pairs of realtime runs, whose medians it reports "
                             "(default 3; 1 with --quick)")
    parser.add_argument("--clock", choices=sorted(CLOCKS), default="wall",
                        help="the clock of the top-level figures (the other is also reported)")


def run_bench_from_args(args: argparse.Namespace) -> int:
    """Runs the benchmark of `args`, writes its files, prints its table.

    `--out` is checked before the benchmark starts and written whole or not at all, as a
    run's (`experiments.run_output.OutputFolder`).
    """
    folder = OutputFolder(args.out, args.overwrite)
    result = run_benchmark(args.scenario, args.overrides, args.quick, args.every, args.rounds,
                           args.clock, realtime_runs=args.realtime_runs)
    table = format_benchmark_table(result)
    with folder.staging() as stage:
        write_benchmark_json(result, stage)
        (stage / "benchmark.md").write_text(table + "\n")
        plot_benchmark(result, stage)
    print(table)
    print(f"wrote {args.out}/benchmark.json, benchmark.md and benchmark.png")
    return 0

