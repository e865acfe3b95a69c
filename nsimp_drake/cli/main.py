"""nsimp-drake: run scenario diagrams and write their metrics, logs and plots.

Usage:
  nsimp-drake compare diagrams/seed_comparison.yaml --out runs/comparison
  nsimp-drake inspect diagrams/interactive.yaml [--duration 10]
  nsimp-drake run diagrams/seed_benchmark.yaml --out runs/seed
  nsimp-drake run diagrams/collision.yaml --out runs/collision --duration 5 --graphviz
  nsimp-drake bench --out runs/bench [--quick]
  nsimp-drake sweep diagrams/nullspace_gain_grid.yaml --out runs/gain_grid [--workers 2]

`inspect` runs the closed loop live in Meshcat (it prints the URL to open): sliders set the
null-space stiffness and damping and move the hand's target, buttons push the elbow, reset
and stop.

`compare` runs every controller variant of a comparison file in every plant condition,
prints the table beside the article's figures, and writes comparison.md/.csv/.json, plots,
and each run's log, metrics and replay under --out.

`sweep` runs a sweep file (a gain grid, or seeded random collisions) on Dask: a local
cluster by default, or an existing one with --scheduler tcp://HOST:PORT. Rows stream into
--out/results.jsonl (and results.parquet at the end); a rerun into the same --out runs only
what is missing. It writes summary.md/.json, plots, and the worst runs' scenarios.

`run` writes into --out: metrics.json, log.npz, scenario.yaml (the scenario as run,
with every default filled in), PNG plots, recording.html (a self-contained Meshcat
replay: open it from disk in a browser), and with --graphviz diagram.dot.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from nsimp_drake.cli.bench import add_bench_arguments, run_bench_from_args
from nsimp_drake.cli.run import run_scenario_file, write_replay
from nsimp_drake.cli.sweep import add_sweep_arguments, run_sweep_from_args
from nsimp_drake.experiments.comparison import print_tables, run_comparison
from nsimp_drake.viz.comparison_plots import plot_comparison
from nsimp_drake.viz.inspect import add_inspect_arguments, run_inspect_from_args


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="nsimp-drake", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("run", help="simulate one scenario file")
    run.add_argument("scenario", type=Path, help="scenario YAML, e.g. diagrams/seed_benchmark.yaml")
    run.add_argument("--out", type=Path, required=True, help="output folder")
    run.add_argument("--duration", type=float, default=None, help="override duration_s [s]")
    run.add_argument("--set", dest="overrides", default=None,
                     help='YAML overrides on top of the file, e.g. "controller: {estimator: off}"')
    run.add_argument("--graphviz", action="store_true", help="also write diagram.dot")
    compare = commands.add_parser("compare", help="compare controllers on the same tasks")
    compare.add_argument("comparison", type=Path, help="e.g. diagrams/seed_comparison.yaml")
    compare.add_argument("--out", type=Path, required=True, help="output folder")
    compare.add_argument("--duration", type=float, default=None,
                         help="shorten every run to this many seconds (for a quick look)")
    compare.add_argument("--workers", type=int, default=None,
                         help="local worker processes (default: the file's); 0 runs in this process")
    compare.add_argument("--scheduler", default=None, metavar="ADDRESS",
                         help="run on an existing Dask cluster, e.g. tcp://127.0.0.1:8786 (it must "
                              "share --out's file system)")
    compare.add_argument("--no-replays", action="store_true", help="skip the recording.html files")
    add_bench_arguments(commands.add_parser("bench", help="the speed benchmark"))
    inspect = commands.add_parser(
        "inspect", help="run the closed loop live in Meshcat (sliders, push, reset)")
    add_inspect_arguments(inspect)
    sweep = commands.add_parser(
        "sweep", help="a gain grid or a Monte Carlo campaign, on Dask (local or a cluster)")
    add_sweep_arguments(sweep)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the `nsimp-drake` console script."""
    args = _parser().parse_args(argv)
    try:
        if args.command == "run":
            metrics = run_scenario_file(args.scenario, args.out, args.duration, args.overrides,
                                        args.graphviz)
            summary = {k: v for k, v in metrics.items() if not isinstance(v, (list, dict))}
            print(json.dumps(summary, indent=2))
            print(f"wrote {args.out}/")
        elif args.command == "inspect":
            return run_inspect_from_args(args)
        elif args.command == "bench":
            return run_bench_from_args(args)
        elif args.command == "sweep":
            return run_sweep_from_args(args)
        elif args.command == "compare":
            results = run_comparison(args.comparison, args.out, args.duration, args.workers,
                                     replay_writer=None if args.no_replays else write_replay,
                                     scheduler=args.scheduler)
            plot_comparison(args.comparison, results, args.out)
            print_tables(args.comparison, results)
            print(f"wrote {args.out}/comparison.md, comparison.csv, comparison.json and plots")
    except (ValueError, RuntimeError, FileNotFoundError) as error:
        print(f"nsimp-drake: error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
