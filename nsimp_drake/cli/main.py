"""nsimp-drake: run scenario diagrams and write their metrics, logs and plots.

Usage:
  nsimp-drake compare diagrams/seed_comparison.yaml --out runs/comparison
  nsimp-drake inspect diagrams/interactive.yaml [--duration 10]
  nsimp-drake run diagrams/seed_benchmark.yaml --out runs/seed
  nsimp-drake run diagrams/collision.yaml --out runs/collision --duration 5 --graphviz
  nsimp-drake run diagrams/collision.yaml --out runs/no_estimator --set "controller: {estimator: 'off'}"
  nsimp-drake sweep diagrams/nullspace_gain_grid.yaml --out runs/gain_grid [--workers 2]
  nsimp-drake bench --out runs/bench [--quick]

`inspect` runs the closed loop live in Meshcat, on localhost (it prints the URL to open):
sliders set the null-space stiffness and damping and move the hand's target, buttons push
the elbow, reset and stop.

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

Everything is checked before anything is written. --out must be new or empty, or hold an
earlier run and come with --overwrite, which replaces that run wholly. The folder appears
whole at the end, also for a run that failed or was interrupted: its metrics.json says so
in "status" (completed, tripped, failed or interrupted) and "status_reason", and its
log.npz holds the samples up to the stop.
"""

from __future__ import annotations

import argparse
import json
import sys
import traceback
from contextlib import nullcontext
from pathlib import Path

from nsimp_drake.cli.bench import add_bench_arguments, run_bench_from_args
from nsimp_drake.cli.run import run_scenario_file, write_replay
from nsimp_drake.cli.sweep import add_sweep_arguments, run_sweep_from_args
from nsimp_drake.experiments.comparison import (
    load_comparison,
    run_comparison,
    run_statuses,
)
from nsimp_drake.experiments.comparison_tables import print_tables
from nsimp_drake.experiments.interrupts import catching_interrupts, interruptible
from nsimp_drake.experiments.run_status import (
    EXIT_CODE_HELP,
    EXIT_INPUT_REFUSED,
    RunStatus,
    exit_code,
    experiment_exit_code,
)
from nsimp_drake.validation import InputError
from nsimp_drake.viz.comparison_plots import plot_comparison
from nsimp_drake.viz.inspect import add_inspect_arguments, run_inspect_from_args
from nsimp_drake.viz.meshcat_host import close_replay_meshcat

PROG = "nsimp-drake"
EXIT_UNEXPECTED = 4  # an error that is not the user's: reported like a failed run


class _Parser(argparse.ArgumentParser):
    """argparse, with a usage error in one line (and exit 2)."""

    def error(self, message: str):
        self.exit(EXIT_INPUT_REFUSED, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _debug_flag(default) -> argparse.ArgumentParser:
    flag = argparse.ArgumentParser(add_help=False)
    flag.add_argument("--debug", action="store_true", default=default,
                      help="show the Python traceback of an error as well")
    return flag


def _parser() -> argparse.ArgumentParser:
    # --debug before or after the command; the command's default must not undo the first.
    common = _debug_flag(argparse.SUPPRESS)
    parser = _Parser(prog=PROG, description=__doc__, epilog=EXIT_CODE_HELP,
                     parents=[_debug_flag(False)],
                     formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    sub = {"parents": [common], "epilog": EXIT_CODE_HELP,
           "formatter_class": argparse.RawDescriptionHelpFormatter}
    run = commands.add_parser("run", help="simulate one scenario file", **sub)
    run.add_argument("scenario", type=Path, help="scenario YAML, e.g. diagrams/seed_benchmark.yaml")
    run.add_argument("--out", type=Path, required=True, help="output folder")
    run.add_argument("--overwrite", action="store_true",
                     help="replace an earlier run in --out (wholly)")
    run.add_argument("--duration", type=float, default=None,
                     help="shorten the run to this many seconds; disturbances after it are left "
                          "out (it says which)")
    run.add_argument("--set", dest="overrides", default=None,
                     help="YAML overrides on top of the file, e.g. "
                          "\"controller: {estimator: 'off'}\" (quote off, on, yes, no: YAML reads "
                          "them as booleans)")
    run.add_argument("--graphviz", action="store_true", help="also write diagram.dot")
    compare = commands.add_parser("compare", help="compare controllers on the same tasks", **sub)
    compare.add_argument("comparison", type=Path, help="e.g. diagrams/seed_comparison.yaml")
    compare.add_argument("--out", type=Path, required=True, help="output folder")
    compare.add_argument("--overwrite", action="store_true",
                         help="replace an earlier comparison in --out (wholly)")
    compare.add_argument("--duration", type=float, default=None,
                         help="shorten every run to this many seconds (for a quick look)")
    compare.add_argument("--workers", type=int, default=None,
                         help="local worker processes (default: the file's); 0 runs in this process")
    compare.add_argument("--scheduler", default=None, metavar="ADDRESS",
                         help="run on an existing Dask cluster, e.g. tcp://127.0.0.1:8786 (it must "
                              "share --out's file system)")
    compare.add_argument("--no-replays", action="store_true", help="skip the recording.html files")
    inspect = commands.add_parser(
        "inspect", help="run the closed loop live in Meshcat (sliders, push, reset)", **sub)
    add_inspect_arguments(inspect)
    sweep = commands.add_parser(
        "sweep", help="a gain grid or a Monte Carlo campaign, on Dask (local or a cluster)",
        **sub)
    add_sweep_arguments(sweep)
    add_bench_arguments(commands.add_parser("bench", help="the speed benchmark", **sub))
    return parser


def _run(args: argparse.Namespace) -> int:
    metrics = run_scenario_file(args.scenario, args.out, args.duration, args.overrides,
                                args.graphviz, overwrite=args.overwrite,
                                progress=lambda line: print(line, flush=True))
    summary = {k: v for k, v in metrics.items() if not isinstance(v, (list, dict))}
    print(json.dumps(summary, indent=2))
    print(f"wrote {args.out}/")
    status = RunStatus.from_metrics(metrics)
    if not status.completed:
        at = "" if status.time_s is None else f" at t = {status.time_s:.3f} s"
        print(f"{PROG}: run {status.state}{at}: {status.reason}; {args.out}/ holds what ran "
              "(see metrics.json)", file=sys.stderr)
    return exit_code(status)


def _compare(args: argparse.Namespace) -> int:
    results = run_comparison(
        args.comparison, args.out, args.duration, args.workers,
        replay_writer=None if args.no_replays else write_replay, scheduler=args.scheduler,
        overwrite=args.overwrite,
        extras=[lambda folder, results: plot_comparison(args.comparison, results, folder)])
    print_tables(load_comparison(args.comparison), results)
    print(f"wrote {args.out}/comparison.md, comparison.csv, comparison.json and plots")
    statuses = run_statuses(results)
    incomplete = [s for s in statuses if not s.completed]
    if incomplete:
        states = sorted({s.state for s in incomplete})
        print(f"{PROG}: {len(incomplete)} of {len(statuses)} runs did not complete "
              f"({', '.join(states)}); the tables mark them", file=sys.stderr)
    return experiment_exit_code(statuses)


_COMMANDS = {"run": _run, "compare": _compare, "inspect": run_inspect_from_args,
             "sweep": run_sweep_from_args, "bench": run_bench_from_args}
# A signal stops these runs at their next step, and they save what they have. A sweep stops
# at once instead: its rows are on disk as they come, and a rerun does only what is missing.
_STOPPED_AT_ONCE = ("sweep",)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the `nsimp-drake` console script; returns the exit code (see --help)."""
    args = _parser().parse_args(argv)
    try:
        with catching_interrupts(), (interruptible() if args.command in _STOPPED_AT_ONCE
                                     else nullcontext()):
            return _COMMANDS[args.command](args)
    except InputError as error:
        return _report(error, args.debug, EXIT_INPUT_REFUSED)
    except KeyboardInterrupt as interrupt:  # before the run could record it
        name = getattr(interrupt, "signal_name", "SIGINT")
        print(f"{PROG}: interrupted by {name}", file=sys.stderr)
        return exit_code(RunStatus("interrupted", signal=name))
    except Exception as error:  # noqa: BLE001 - one line, not a traceback, unless --debug
        return _report(error, args.debug, EXIT_UNEXPECTED, prefix=f"{type(error).__name__}: ")
    finally:
        close_replay_meshcat()


def _report(error: BaseException, debug: bool, code: int, prefix: str = "") -> int:
    if debug:
        traceback.print_exception(error)
    lines = str(error).strip().splitlines() or [""]
    hint = "" if debug else " (--debug shows the traceback)" if code != EXIT_INPUT_REFUSED else ""
    print(f"{PROG}: error: {prefix}{lines[0]}{hint}", file=sys.stderr)
    return code


if __name__ == "__main__":
    sys.exit(main())
