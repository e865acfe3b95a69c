"""`nsimp-drake sweep`: a gain grid or a Monte Carlo campaign on Dask, with a progress bar,
results streamed to disk, a summary, plots, and the worst runs saved to rerun alone."""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from pathlib import Path

from nsimp_drake.experiments.engine import DEFAULT_WORKERS
from nsimp_drake.experiments.run_status import (
    RUN_STATES,
    RunStatus,
    experiment_exit_code,
)
from nsimp_drake.experiments.sweep import run_sweep
from nsimp_drake.experiments.sweep_results import (
    reproduce_command,
    summarize,
    worst_runs,
    write_report,
)
from nsimp_drake.validation import check_integer
from nsimp_drake.viz.sweep_plots import plot_sweep

__all__ = ["add_sweep_arguments", "run_sweep_from_args"]

WORST_RUNS = 5


def add_sweep_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Adds the arguments of `sweep`."""
    parser.add_argument("sweep", type=Path, help="sweep YAML, e.g. diagrams/nullspace_gain_grid.yaml")
    parser.add_argument("--out", type=Path, required=True,
                        help="output folder; a rerun into it runs only what is missing")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="an existing Dask scheduler, e.g. tcp://127.0.0.1:8786 (default: a "
                             "local cluster of --workers processes)")
    parser.add_argument("--workers", type=int, default=None,
                        help=f"local worker processes (default: the file's, {DEFAULT_WORKERS}); "
                             "0 runs in this process")
    parser.add_argument("--limit", type=int, default=None, metavar="K",
                        help="run at most K of the runs not done yet")
    return parser


def run_sweep_from_args(args: argparse.Namespace) -> int:
    """Runs the sweep of parsed `add_sweep_arguments` arguments; returns the exit code."""
    from tqdm import tqdm

    if args.workers is not None:
        check_integer("--workers", args.workers, 0)
    if args.limit is not None:
        check_integer("--limit", args.limit, 0)
    bar: dict = {}

    def on_plan(total: int, to_run: int) -> None:
        print(f"{total} runs planned, {total - to_run} already done, {to_run} to run", flush=True)
        bar["tqdm"] = tqdm(total=to_run, unit="run", file=sys.stderr, dynamic_ncols=True)

    def on_rows(rows: list[dict]) -> None:
        bar["tqdm"].update(len(rows))

    start = time.perf_counter()
    try:
        config, runs, store = run_sweep(args.sweep, args.out, workers=args.workers,
                                        scheduler=args.scheduler, limit=args.limit,
                                        on_rows=on_rows, on_plan=on_plan)
    finally:
        if "tqdm" in bar:
            bar["tqdm"].close()
    rows = store.rows()
    scenarios = {run.run_id: run for run in runs}
    worst_dir = Path(args.out) / "worst"
    worst_dir.mkdir(exist_ok=True)
    worst = []
    for row in worst_runs(rows, WORST_RUNS):
        scenario_file = worst_dir / f"{row['run_id']}.yaml"
        scenario_file.write_text(scenarios[row["run_id"]].scenario_yaml())
        worst.append((row, reproduce_command(scenario_file, row["run_id"])))
    summary = summarize(rows)
    summary["wall_time_s"] = time.perf_counter() - start
    print(write_report(config.name, summary, worst, Path(args.out)), end="")
    plots = plot_sweep(config, rows, args.out)
    print(f"{len(rows)} of {len(runs)} runs done in {summary['wall_time_s']:.0f} s; wrote "
          f"{args.out}/results.jsonl, results.parquet, summary.md, summary.json and "
          f"{len(plots)} plot(s)")
    incomplete = Counter(row.get("status") for row in rows if row.get("status") != "completed")
    if incomplete:
        counts = ", ".join(f"{count} {state}" for state, count in sorted(incomplete.items()))
        print(f"nsimp-drake: {sum(incomplete.values())} of {len(rows)} runs did not complete "
              f"({counts}); results.jsonl and summary.md mark them", file=sys.stderr)
    return experiment_exit_code(RunStatus(row["status"]) for row in rows
                                if row.get("status") in RUN_STATES)
