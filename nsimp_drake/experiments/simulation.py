"""Runs a scenario's diagram with Drake's Simulator and collects a RunLog."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from nsimp_drake.control.model_terms import linear_first
from nsimp_drake.control.nullspace import NullSpaceBasis, nullspace_inverse
from nsimp_drake.control.orientation import orientation_errors, quaternions
from nsimp_drake.experiments.diagram import DiagramHandles, make_diagram
from nsimp_drake.experiments.run_log import DisturbanceWindow, RunLog
from nsimp_drake.experiments.scenario import Scenario, task_dimension
from nsimp_drake.plant.measurement_noise import seed_noise
from nsimp_drake.tasks.pose_sample import sample_poses

# Log samples per batch of the recomputed errors and ν (memory ∝ chunk, not duration).
_LOG_CHUNK = 2048


def simulate(scenario: Scenario, meshcat: Meshcat | None = None, graphviz_path: Path | None = None
             ) -> tuple[RunLog, DiagramHandles]:
    """Builds the diagram, simulates `scenario.duration_s` from rest at q0, and returns the log.

    With `graphviz_path`, the diagram's Graphviz text is written there first.

    The logged task errors are recomputed from the true plant state, not taken from
    the controller, so they stay true when the controller's model or sensing is wrong.
    """
    diagram, handles = make_diagram(scenario, meshcat)
    if graphviz_path is not None:
        Path(graphviz_path).write_text(diagram.GetGraphvizString(max_depth=1))
    simulator = make_simulator(scenario, diagram, handles)
    context = simulator.get_mutable_context()
    if meshcat is not None:
        meshcat.StartRecording()
    wall_time, _ = advance(simulator, scenario.duration_s)
    if meshcat is not None:
        meshcat.StopRecording()
    return collect_log(scenario, handles, diagram, context, wall_time), handles


def advance(simulator: Simulator, duration_s: float) -> tuple[float, float]:
    """Initializes `simulator` and advances it to `duration_s` [s]; returns the wall-clock and
    this process's CPU time it took [s] (the realtime factor is `duration_s` / wall-clock)."""
    wall_start, cpu_start = time.perf_counter(), time.process_time()
    simulator.Initialize()
    simulator.AdvanceTo(duration_s)
    return time.perf_counter() - wall_start, time.process_time() - cpu_start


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
    (ν on a basis anchored at q0), so that every controller is measured the same way.
    """
    logs = {name: logger.FindLog(context) for name, logger in handles.loggers.items()}
    count = min(len(log.sample_times()) for log in logs.values())
    t = logs["state"].sample_times()[:count]
    data = {name: log.data()[:, :count].T for name, log in logs.items()}
    n = handles.plant.num_positions()
    q, v = data["state"][:, :n], data["state"][:, n:]

    m = task_dimension(scenario.controller)
    dynamics = handles.plant_dynamics
    basis = NullSpaceBasis.anchored_at(dynamics.jacobian(handles.q0)[:m])
    desired = sample_poses(handles.trajectory_source.trajectory(), t)
    p_WE = np.empty((count, 3))
    quat_WE = np.empty((count, 4))
    e_t = np.empty((count, m))
    e_v = np.empty((count, m))
    nu = np.empty((count, n - m))
    # In chunks, so that the batched null-space basis stays a few MB whatever the duration.
    for start in range(0, count, _LOG_CHUNK):
        chunk = slice(start, start + _LOG_CHUNK)
        p_WE[chunk], R_WE = dynamics.poses_in_world(q[chunk])
        quat_WE[chunk] = quaternions(R_WE)
        B, J = dynamics.mass_matrices_and_jacobians(q[chunk])
        J = J[:, :m]
        error = desired.p_WE[chunk] - p_WE[chunk]
        if m == 6:
            error = np.concatenate((error, orientation_errors(desired.R_WE[chunk], R_WE)), axis=1)
        e_t[chunk] = error
        e_v[chunk] = linear_first(desired.V_WE[chunk], axis=1)[:, :m] - _times(J, v[chunk])
        nu[chunk] = _times(nullspace_inverse(basis(J), B), v[chunk])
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
    )
