"""`inspect`: run the closed loop live in Drake's Meshcat and explore the controller by hand.

`run_inspect(scenario_path)` loads a scenario, starts Meshcat on localhost (or uses the
one given; `--host` serves on another interface, to anyone who reaches it), prints its
URL, and runs the closed loop of `make_diagram` in real time until the "Stop"
button, Ctrl-C, or `duration_s` of simulated time. It never waits for a browser: the
simulation runs whether or not a page is connected.

The desired pose of E comes from an `InteractiveTargetSource` (the scenario's trajectory
is not used; the target starts at E's pose at q0), and a "Push elbow" button drives an
`ElbowPush` added through make_diagram's `extra_spatial_forces` hook.

GUI (Meshcat's control panel; slider names are the constants below):

- `K_q [N m/rad]`, `D_q [N m s/rad]`: the null-space stiffness and damping, one value for
  every joint (`NullSpaceImpedanceController.set_nullspace_gains`); until a slider is
  moved the scenario's own diagonals stay in force.
- `target x/y/z [m]`, `target roll/pitch/yaw [rad]`: the goal of E as an offset from its
  start pose (W-frame position, and a W-frame roll-pitch-yaw applied to the start
  orientation). The target follows through a critically damped filter (5 rad/s), whose
  velocity and acceleration go to the controller (see tasks/interactive_target_source.py).
- `push force [N]`, `push duration [s]` and the "Push elbow" button: a constant force on
  the arm's elbow body at its push point (`ArmData.elbow_push_point`), normal to the
  shoulder–elbow–wrist plane at
  the press (the direction the elbow moves in the null space; see plant/elbow_push.py),
  drawn as a red arrow while it acts.
- "Reset": the arm back at q0 at rest, the estimator re-initialized (Simulator.Initialize
  re-runs the controller's initialization event), the push cancelled, the target and
  its sliders back to zero offset. Simulated time keeps running.
- "Stop": ends the run.
- Readouts (sliders written by the program; dragging them does nothing):
  `hand dev [mm]` = ‖p_d − p_e‖ (the hand deviation) and `|nu| [rad/s]` = |ν|, the
  null-space velocity Z# q̇ (basis anchored at q0, from the true state, as in the run
  logs). The same values are printed to the terminal about twice a second.
- Keys (with the page focused): P pushes, R resets.
- Scene: the arm, the target triad at the (filtered) desired pose, a faint triad at the
  commanded goal, the push arrow, and the ghost of the preferred posture q_d.

Between chunks of `CHUNK_S` simulated seconds the loop reads the GUI, applies what
changed, updates the scene and the readouts, records one `InspectSample`, and calls
`on_step(session)`. A test drives it through Meshcat's own API from `on_step`:
`meshcat.SetSliderValue(name, value)` for sliders, and `session.press(name)` for
buttons, which sends Meshcat the websocket message a browser sends on a click
(`Meshcat._InjectWebsocketMessage`, bound in pydrake but underscored), so the click goes
through `GetButtonClicks` like a real one.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

from pydrake.geometry import Meshcat

from nsimp_drake.experiments.interrupts import pending_signal
from nsimp_drake.experiments.run_status import RunStatus, exit_code
from nsimp_drake.experiments.scenario import load_scenario_located
from nsimp_drake.validation import check_number
from nsimp_drake.viz.inspect_gui import InspectResult
from nsimp_drake.viz.inspect_session import InspectSession
from nsimp_drake.viz.meshcat_host import LOCALHOST, make_meshcat

__all__ = ["add_inspect_arguments", "run_inspect", "run_inspect_from_args"]


def run_inspect(scenario_path: str | Path, duration_s: float | None = None,
                meshcat: Meshcat | None = None, realtime_rate: float = 1.0,
                on_step: Callable[[InspectSession], None] | None = None, *,
                print_period_s: float | None = 0.5,
                graphviz_path: str | Path | None = None, host: str = LOCALHOST) -> InspectResult:
    """Runs the scenario's closed loop live in Meshcat until stopped; see the module docstring.

    Args:
        scenario_path: scenario YAML (e.g. diagrams/interactive.yaml); its trajectory is
            replaced by the live target, and its controller must be the null-space one.
        duration_s: stop after this much simulated time [s]; None runs until the "Stop"
            button or Ctrl-C.
        meshcat: the Meshcat to use; by default a new one on `host` (a free port from 7000).
        realtime_rate: the simulator's target realtime rate; 0 runs as fast as possible.
        on_step: called with the InspectSession after every chunk of CHUNK_S.
        print_period_s: wall-clock period of the terminal readout [s]; None prints nothing
            but the URL.
        graphviz_path: if given, the diagram's Graphviz text is written there first.
        host: the interface a new Meshcat serves on. The default, localhost, keeps the
            session to this machine; any other lets whoever reaches that interface watch,
            push the arm, change its gains and stop it.

    Returns the samples (one per chunk), the pushes, resets, why it stopped, and the URL.
    Raises FieldError for an invalid scenario or a controller other than the null-space one.
    """
    scenario, locations = load_scenario_located(scenario_path)
    if duration_s is not None:
        check_number("--duration", duration_s, 0.0, low_open=True, unit="s")
    with locations.blaming():
        InspectSession.check(scenario, realtime_rate)
    if meshcat is None:
        meshcat = make_meshcat(host)
    print(f"Meshcat: {meshcat.web_url()}  (open it in a browser; the simulation does not wait)",
          flush=True)
    with locations.blaming():
        session = InspectSession(scenario, meshcat, realtime_rate, print_period_s, graphviz_path)
    return session.run(duration_s, on_step)


def add_inspect_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Adds the arguments of `inspect` (shared by the CLI subcommand and scripts/inspect_arm.py)."""
    parser.add_argument("scenario", type=Path, help="scenario YAML, e.g. diagrams/interactive.yaml")
    parser.add_argument("--duration", type=float, default=None,
                        help="stop after this much simulated time [s] (default: run until the "
                             "Stop button or Ctrl-C)")
    parser.add_argument("--realtime-rate", type=float, default=1.0,
                        help="target realtime rate (default 1; 0 runs as fast as possible)")
    parser.add_argument("--graphviz", type=Path, default=None, metavar="PATH",
                        help="write the diagram's Graphviz text to PATH first")
    parser.add_argument("--host", default=LOCALHOST,
                        help="interface Meshcat serves on (default localhost). WARNING: any other "
                             "(e.g. 0.0.0.0) lets anyone who reaches it watch, push the arm, "
                             "change its gains and stop it")
    return parser


def run_inspect_from_args(args: argparse.Namespace) -> int:
    """Runs `run_inspect` for parsed `add_inspect_arguments` arguments; returns the exit code:
    0, or 130/143 when SIGINT/SIGTERM stopped it."""
    if args.host != LOCALHOST:
        print(f"warning: Meshcat serves on {args.host!r}: whoever reaches it can push the arm, "
              "change its gains and stop it", file=sys.stderr, flush=True)
    result = run_inspect(args.scenario, duration_s=args.duration, realtime_rate=args.realtime_rate,
                         graphviz_path=args.graphviz, host=args.host)
    t_end = float(result.t[-1]) if result.t.size else 0.0
    print(f"stopped ({result.stop_reason}) at t = {t_end:.2f} s after {result.wall_time_s:.1f} s, "
          f"{len(result.pushes)} push(es), {len(result.resets)} reset(s)", flush=True)
    name = pending_signal()
    return 0 if name is None else exit_code(RunStatus("interrupted", signal=name))
