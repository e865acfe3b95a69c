"""Runs a scenario's diagram with Drake's Simulator and collects a RunLog, whole or partial."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import Context, Diagram, EventStatus

from nsimp_drake.control.model_terms import linear_first
from nsimp_drake.control.nullspace import NullSpaceBasis, nullspace_inverse
from nsimp_drake.control.orientation import orientation_errors, quaternions
from nsimp_drake.control.singularity import nullspace_basis_at
from nsimp_drake.experiments.diagram import DiagramHandles, make_diagram
from nsimp_drake.experiments.interrupts import pending_signal
from nsimp_drake.experiments.run_log import DisturbanceWindow, RunLog
from nsimp_drake.experiments.run_status import RunStatus, RunStopped, one_line
from nsimp_drake.experiments.scenario import Scenario, task_dimension
from nsimp_drake.plant.measurement_noise import seed_noise
from nsimp_drake.tasks.pose_sample import sample_poses

# Log samples per batch of the recomputed errors and ν (memory ∝ chunk, not duration).
_LOG_CHUNK = 2048

Monitor = Callable[[Context], "RunStatus | None"]
"""Called after every step with the root context; a RunStatus it returns stops the run."""


def simulate(scenario: Scenario, meshcat: Meshcat | None = None, graphviz_path: Path | None = None,
             *, monitors: Sequence[Monitor] = (),
             built: tuple[Diagram, DiagramHandles] | None = None) -> tuple[RunLog, DiagramHandles]:
    """Builds the diagram, simulates `scenario.duration_s` from rest at q0, and returns the log.

    With `graphviz_path`, the diagram's Graphviz text is written there first. `built` is
    the diagram and handles of `make_diagram(scenario, meshcat)`, if already made (a
    caller that checks the scenario before writing anything).

    The logged task errors are recomputed from the true plant state, not taken from
    the controller, so they stay true when the controller's model or sensing is wrong.

    A run that stops early still returns the log of the samples so far, with its
    `status` saying why: `failed` if a system raised (the reason is the error's first
    line), `interrupted` on SIGINT or SIGTERM (see `experiments.interrupts`), or what one
    of `monitors` returned (e.g. `tripped`). A run stopped before its first sample raises
    RunStopped, which carries the status. A refused scenario raises FieldError, before
    anything runs.
    """
    diagram, handles = built if built is not None else make_diagram(scenario, meshcat)
    if graphviz_path is not None:
        Path(graphviz_path).write_text(diagram.GetGraphvizString(max_depth=1))
    simulator = make_simulator(scenario, diagram, handles)
    context = simulator.get_mutable_context()
    watch = _StopWatch(diagram, monitors)
    simulator.set_monitor(watch)
    if meshcat is not None:
        meshcat.StartRecording()
    wall_start = time.perf_counter()
    try:
        simulator.Initialize()
        simulator.AdvanceTo(scenario.duration_s)
        status = watch.status or run_status(handles, context)
    except KeyboardInterrupt as error:  # an Interrupted, or a Ctrl-C outside catching_interrupts
        name = getattr(error, "signal_name", "SIGINT")
        status = RunStatus("interrupted", f"stopped by {name}", context.get_time(), signal=name)
    except Exception as error:  # noqa: BLE001 - a system raised: keep what came before, say what
        status = RunStatus("failed", one_line(error), context.get_time())
    finally:
        wall_time = time.perf_counter() - wall_start
        if meshcat is not None:
            meshcat.StopRecording()
    return _partial_log(scenario, handles, diagram, context, wall_time, status), handles


class _StopWatch:
    """The Simulator's monitor: stops the run on a signal or on a monitor's RunStatus."""

    def __init__(self, diagram, monitors: Sequence[Monitor]):
        self._diagram = diagram
        self._monitors = list(monitors)
        self.status: RunStatus | None = None

    def __call__(self, context: Context) -> EventStatus:
        name = pending_signal()
        if name is not None:
            self.status = RunStatus("interrupted", f"stopped by {name}", context.get_time(),
                                    signal=name)
        for monitor in self._monitors:
            if self.status is None:
                self.status = monitor(context)
        if self.status is None:
            return EventStatus.Succeeded()
        return EventStatus.ReachedTermination(self._diagram, self.status.reason or self.status.state)


def _partial_log(scenario: Scenario, handles: DiagramHandles, diagram, context, wall_time: float,
                 status: RunStatus) -> RunLog:
    """The log of the samples taken so far, carrying `status`; RunStopped if there is none."""
    if handles.loggers["state"].FindLog(context).num_samples() == 0:
        raise RunStopped(status)
    try:
        log = collect_log(scenario, handles, diagram, context, wall_time)
    except Exception as error:
        if status.completed:
            raise
        raise RunStopped(status) from error
    log.status = status
    if not status.completed:  # windows that had not started do not belong to this log
        end = float(log.t[-1])
        log.disturbances = [DisturbanceWindow(d.name, d.start_s, min(d.end_s, end))
                            for d in log.disturbances if d.start_s <= end]
    return log


def run_status(handles: DiagramHandles, context) -> RunStatus:
    """`tripped` with the safety monitor's reason, time and joint if it stopped the run (its
    own termination request, at the step that broke a bound), else `completed` (the root
    `context` after the run)."""
    monitor = handles.monitor
    if monitor is None:
        return RunStatus()
    latched = monitor.trip(monitor.GetMyContextFromRoot(context))
    if latched is None:
        return RunStatus()
    trip, time_s = latched
    return RunStatus("tripped", monitor.describe(trip), time_s, monitor.joint_name(trip.joint))


def make_simulator(scenario: Scenario, diagram, handles: DiagramHandles) -> Simulator:
    """A Simulator of `diagram` as the scenario configures it, the arm at rest at q0, noise seeded."""
    simulator = Simulator(diagram)
    ApplySimulatorConfig(scenario.simulator, simulator)
    context = simulator.get_mutable_context()
    handles.plant.SetPositions(handles.plant.GetMyMutableContextFromRoot(context), handles.q0)
    seed_noise(diagram, context, scenario.plant_effects.noise)
    return simulator


def _times(matrices: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """Row k: matrices[k] @ vectors[k], for (k, a, b) and (k, b)."""
    return np.einsum("kab,kb->ka", matrices, vectors)


def collect_log(scenario: Scenario, handles: DiagramHandles, diagram, context, wall_time_s: float
                ) -> RunLog:
    """Reads the loggers of a simulated diagram into a RunLog.

    Task errors and the null-space velocity ν are recomputed from the true plant state
    (ν on a basis anchored at q0, damped near singularities as the law's is), so that every
    controller is measured the same way.
    """
    logs = {name: logger.FindLog(context) for name, logger in handles.loggers.items()}
    count = min(len(log.sample_times()) for log in logs.values())
    data = {name: log.data()[:, :count].T for name, log in logs.items()}
    # A run the monitor stopped on a NaN ends at its last finite sample.
    finite = np.all([np.all(np.isfinite(x), axis=1) for x in data.values()], axis=0)
    count = max(1, int(np.argmin(finite))) if not finite.all() else count
    t = logs["state"].sample_times()[:count]
    data = {name: x[:count] for name, x in data.items()}
    n = handles.plant.num_positions()
    q, v = data["state"][:, :n], data["state"][:, n:]

    m = task_dimension(scenario.controller)
    dynamics = handles.plant_dynamics
    basis = NullSpaceBasis.anchored_at(dynamics.jacobian(handles.q0)[:m])
    damping = getattr(scenario.controller, "singularity", None)  # our law's, else the default
    desired = sample_poses(handles.trajectory_source.trajectory(), t)
    p_WE = np.empty((count, 3))
    quat_WE = np.empty((count, 4))
    e_t = np.empty((count, m))
    e_v = np.empty((count, m))
    nu = np.empty((count, n - m))
    # In chunks, so that the batched null-space basis stays a few MB whatever the duration.
    for start in range(0, count, _LOG_CHUNK):
        chunk = slice(start, start + _LOG_CHUNK)
        B, J, p_WE[chunk], R_WE = dynamics.compiled_mass_matrices_jacobians_and_poses(q[chunk])
        quat_WE[chunk] = quaternions(R_WE)
        J = J[:, :m]
        error = desired.p_WE[chunk] - p_WE[chunk]
        if m == 6:
            error = np.concatenate((error, orientation_errors(desired.R_WE[chunk], R_WE)), axis=1)
        e_t[chunk] = error
        e_v[chunk] = linear_first(desired.V_WE[chunk], axis=1)[:, :m] - _times(J, v[chunk])
        nu[chunk] = _times(nullspace_inverse(nullspace_basis_at(basis, J, B, damping), B),
                           v[chunk])
    p_WE_desired = desired.p_WE

    windows = [DisturbanceWindow(d.name, d.start_s, min(d.start_s + d.duration_s, scenario.duration_s))
               for d in scenario.disturbances if d.start_s < scenario.duration_s]
    return RunLog(
        scenario_name=scenario.name, t=t, q=q, v=v, tau=data["tau"],
        gamma=data["gamma"] if "gamma" in data else np.zeros_like(q),
        e_t=e_t, e_v=e_v, nu=nu, p_WE=p_WE, p_WE_desired=p_WE_desired,
        q_desired=scenario.preferred_posture(), disturbances=windows, wall_time_s=wall_time_s,
        tau_ext=data["tau_ext"], tau_applied=data["tau_applied"],
        effort_limits=handles.effects.effort_limits,
        position_limits=np.vstack((handles.plant.GetPositionLowerLimits(),
                                   handles.plant.GetPositionUpperLimits())),
        quat_WE=quat_WE, velocity_limits=handles.plant.GetVelocityUpperLimits(),
        limit_activity=data.get("limit_activity"),
    )
