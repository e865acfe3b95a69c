"""The replay scene of a finished run, everything but the arm: paths, traces, the target,
force arrows and the ghost (`add_scene_items`), and their animation (`animate_scene_items`).
See `viz.replay` for the scene tree.

A position-only task (m = 3) tracks no orientation, so its target is a sphere (a position),
not a triad, and two triads ride on the hand instead: its orientation now, and, faint, its
orientation at the start; the angle between them is the drift `metrics.json` reports."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import Meshcat, MeshcatAnimation, Sphere
from pydrake.math import RigidTransform

from nsimp_drake.arms.dynamics import ArmDynamics
from nsimp_drake.control.nullspace import NullSpaceBasis
from nsimp_drake.experiments.diagram import make_plant_dynamics
from nsimp_drake.experiments.run_log import RunLog
from nsimp_drake.experiments.scenario import Scenario
from nsimp_drake.plant.disturbances import ForcePulse, JointTorque, NullSpaceTorque
from nsimp_drake.tasks.trajectories import make_trajectory
from nsimp_drake.viz.meshcat_items import (
    ACTUAL_PATH,
    ACTUAL_PATH_RGBA,
    ACTUAL_PATH_TUBE_RADIUS_M,
    ARROW_STANDOFF_M,
    DESIRED_PATH,
    DESIRED_PATH_RGBA,
    DESIRED_PATH_TUBE_RADIUS_M,
    DESIRED_PATH_TUBE_RGBA,
    ELBOW_TRACE,
    ELBOW_TRACE_RGBA,
    FORCE_ARROW_LENGTH_RANGE_M,
    FORCE_ARROW_M_PER_N,
    FORCE_PULSE_RGBA,
    FORCES,
    GENERALIZED_ARROW_LENGTH_M,
    GENERALIZED_FORCE_RGBA,
    HAND_START_TRIAD,
    HAND_TRIAD,
    TARGET_RGBA,
    TARGET_SPHERE_RADIUS_M,
    TARGET_TRIAD,
    GhostArm,
    add_arrow,
    add_target_triad,
    arrow_pose,
)
from nsimp_drake.viz.polylines import (
    decimate,
    meshcat_columns,
    simplify_polyline,
    tube_mesh,
)

__all__ = ["ReplayScene", "add_scene_items", "animate_scene_items"]


@dataclass
class _Arrow:
    path: str
    kind: str  # "pulse" or "generalized"
    disturbance: object
    start_s: float
    end_s: float


@dataclass
class _Chunk:
    path: str
    show_frame: int  # frame at which it becomes visible


@dataclass
class ReplayScene:
    """What `add_scene_items` put in Meshcat, plus what is needed to animate it."""

    frame_rate_hz: float
    frame_times: np.ndarray  # (K,) sim time of each animation frame [s]
    frame_samples: np.ndarray  # (K,) index into the log of each frame
    X_WE_desired: list[RigidTransform]  # (K) desired pose of E per frame
    dynamics: ArmDynamics  # the simulated arm's model, for the arrows' kinematics
    arrows: list[_Arrow] = field(default_factory=list)
    # Direction in W of each arrow that shows, when it first does (in scenario order),
    # filled in by animate_scene_items.
    arrow_directions: list[np.ndarray] = field(default_factory=list)
    chunks: list[_Chunk] = field(default_factory=list)
    ghost: GhostArm | None = None
    # For a position-only task: X_WE per frame (the hand's triad); None otherwise.
    X_WE: list[RigidTransform] | None = None

    @property
    def num_frames(self) -> int:
        return int(self.frame_times.shape[0])


def add_scene_items(meshcat: Meshcat, log: RunLog, scenario: Scenario, *,
                    frame_rate_hz: float = 30.0, chunk_frames: int = 2,
                    ghost_opacity: float = 0.3) -> ReplayScene:
    """Adds the static part of the replay scene for `log` (everything but the arm).

    Desired path, actual path and elbow chunks (hidden until animated), the target triad,
    the force arrows (hidden), and the ghost at the preferred posture. Returns a
    `ReplayScene` for `animate_scene_items`.
    """
    if not frame_rate_hz > 0.0:
        raise ValueError(f"frame_rate_hz must be > 0, got {frame_rate_hz}")
    if chunk_frames < 1:
        raise ValueError(f"chunk_frames must be >= 1, got {chunk_frames}")
    t = log.t
    num_frames = int(math.floor((t[-1] - t[0]) * frame_rate_hz + 1e-9)) + 1
    frame_times = t[0] + np.arange(num_frames) / frame_rate_hz
    frame_samples = _nearest_samples(t, frame_times)

    scenario = scenario.resolved()
    dynamics = make_plant_dynamics(scenario)
    X_WE_desired = _desired_poses(log, scenario, dynamics, frame_samples)
    scene = ReplayScene(frame_rate_hz, frame_times, frame_samples, X_WE_desired, dynamics)

    # Desired path: one static line, decimated to a few hundred hertz, inside a thin
    # translucent tube (WebGL draws lines one pixel wide, which is hard to see).
    stride = max(1, int(round(1.0 / (200.0 * _log_period(log)))))
    meshcat.SetLine(DESIRED_PATH, meshcat_columns(decimate(log.p_WE_desired, stride)), 2.0, DESIRED_PATH_RGBA)
    corners = simplify_polyline(log.p_WE_desired, tolerance=5e-4)
    if corners.shape[0] >= 2:
        vertices, faces = tube_mesh(corners, DESIRED_PATH_TUBE_RADIUS_M)
        meshcat.SetTriangleMesh(f"{DESIRED_PATH}/tube", vertices, faces, DESIRED_PATH_TUBE_RGBA)

    # Actual path and elbow trace: chunks of `chunk_frames` frames, each shown once the arm
    # has passed its end, so the trace never runs ahead of the arm.
    kinematics = _Kinematics(dynamics, scenario.load_arm().elbow_body)
    for k, start in enumerate(range(0, num_frames - 1, chunk_frames)):
        end = min(start + chunk_frames, num_frames - 1)
        i0, i1 = frame_samples[start], frame_samples[end]
        samples = np.unique(np.r_[np.arange(i0, i1, max(1, (i1 - i0) // (4 * chunk_frames))), i1])
        if samples.size < 2:
            continue
        p_W_elbow = np.array([kinematics.elbow_position(log.q[i]) for i in samples])
        for root, points, rgba, tube_radius in (
                (ACTUAL_PATH, log.p_WE[samples], ACTUAL_PATH_RGBA, ACTUAL_PATH_TUBE_RADIUS_M),
                (ELBOW_TRACE, p_W_elbow, ELBOW_TRACE_RGBA, None)):
            path = f"{root}/{k}"
            meshcat.SetLine(path, meshcat_columns(points), 2.0, rgba)
            if tube_radius is not None:
                # A thin opaque tube as well, so the trace shows inside the desired path's tube.
                corners = simplify_polyline(points, tolerance=2e-4)
                if corners.shape[0] >= 2:
                    vertices, faces = tube_mesh(corners, tube_radius, sides=6)
                    meshcat.SetTriangleMesh(f"{path}/tube", vertices, faces, rgba)
            meshcat.SetProperty(path, "visible", False)
            scene.chunks.append(_Chunk(path, end))

    if log.m < 6:
        meshcat.SetObject(TARGET_TRIAD, Sphere(TARGET_SPHERE_RADIUS_M), TARGET_RGBA)
        scene.X_WE = [dynamics.pose(log.q[i]) for i in frame_samples]
        add_target_triad(meshcat, HAND_TRIAD, length=0.1, radius=0.004)
        add_target_triad(meshcat, HAND_START_TRIAD, length=0.1, radius=0.004, opacity=0.35)
        meshcat.SetTransform(HAND_TRIAD, scene.X_WE[0])
        meshcat.SetTransform(HAND_START_TRIAD, scene.X_WE[0])
    else:
        add_target_triad(meshcat, TARGET_TRIAD)
    meshcat.SetTransform(TARGET_TRIAD, X_WE_desired[0])

    for disturbance in scenario.disturbances:
        path = f"{FORCES}/{disturbance.name}"
        if isinstance(disturbance, ForcePulse):
            magnitude = float(np.linalg.norm(disturbance.force_W))
            if magnitude == 0.0:
                continue
            length = float(np.clip(FORCE_ARROW_M_PER_N * magnitude, *FORCE_ARROW_LENGTH_RANGE_M))
            add_arrow(meshcat, path, length, FORCE_PULSE_RGBA, radius=0.01)
            kind = "pulse"
        elif isinstance(disturbance, (NullSpaceTorque, JointTorque)):
            add_arrow(meshcat, path, GENERALIZED_ARROW_LENGTH_M, GENERALIZED_FORCE_RGBA, radius=0.008)
            kind = "generalized"
        else:  # pragma: no cover - the scenario schema has no other kind
            continue
        meshcat.SetProperty(path, "visible", False)
        scene.arrows.append(_Arrow(path, kind, disturbance, disturbance.start_s,
                                   disturbance.start_s + disturbance.duration_s))

    ghost = GhostArm(meshcat, scenario, opacity=ghost_opacity)
    ghost.set_positions(log.q_desired)
    scene.ghost = ghost
    return scene


def animate_scene_items(animation: MeshcatAnimation, scene: ReplayScene, log: RunLog,
                        scenario: Scenario) -> None:
    """Writes the frames of the scene items of `add_scene_items` into `animation`."""
    for k, X in enumerate(scene.X_WE_desired):
        animation.SetTransform(k, TARGET_TRIAD, X)
    if scene.X_WE is not None:
        R_WE_start = scene.X_WE[0].rotation()
        for k, X in enumerate(scene.X_WE):
            animation.SetTransform(k, HAND_TRIAD, X)
            animation.SetTransform(k, HAND_START_TRIAD, RigidTransform(R_WE_start, X.translation()))
    for chunk in scene.chunks:
        animation.SetProperty(0, chunk.path, "visible", False)
        animation.SetProperty(chunk.show_frame, chunk.path, "visible", True)

    if not scene.arrows:
        return
    dynamics = scene.dynamics
    kinematics = _Kinematics(dynamics, scenario.load_arm().elbow_body)
    # The task size of the run (the log's m); the disturbance system anchors its null-space
    # basis at q0 in the same way (the anchor only matters for r > 1).
    basis = NullSpaceBasis.anchored_at(dynamics.jacobian(scenario.initial_posture())[:log.m])
    for arrow in scene.arrows:
        frames = _frames_in_window(scene.frame_times, arrow.start_s, arrow.end_s)
        animation.SetProperty(0, arrow.path, "visible", False)
        if frames.size == 0:
            continue
        shown = []
        for k in frames:
            X = _arrow_pose_at(arrow, log.q[scene.frame_samples[k]], scene.frame_times[k],
                               kinematics, basis)
            if X is not None:
                animation.SetTransform(int(k), arrow.path, X)
                if not shown:
                    scene.arrow_directions.append(np.array(X.rotation().matrix()[:, 2]))
                shown.append(int(k))
        if shown:
            animation.SetProperty(shown[0], arrow.path, "visible", True)
            if shown[-1] + 1 < scene.num_frames:
                animation.SetProperty(shown[-1] + 1, arrow.path, "visible", False)


def _log_period(log: RunLog) -> float:
    return float(np.median(np.diff(log.t))) if log.N > 1 else 1.0


def _nearest_samples(t: np.ndarray, times: np.ndarray) -> np.ndarray:
    right = np.clip(np.searchsorted(t, times), 1, max(1, t.size - 1))
    left = right - 1
    if t.size == 1:
        return np.zeros(times.shape, dtype=int)
    pick_left = np.abs(times - t[left]) <= np.abs(t[right] - times)
    return np.where(pick_left, left, right).astype(int)


class _Kinematics:
    """Poses and Jacobians of the simulated arm's model, on a private context."""

    def __init__(self, dynamics: ArmDynamics, elbow_body: str):
        self.dynamics = dynamics
        self.plant = dynamics.plant
        self._context = self.plant.CreateDefaultContext()
        self.elbow_body = self.plant.GetBodyByName(elbow_body)

    def body_pose(self, q: np.ndarray, body) -> RigidTransform:
        self.plant.SetPositions(self._context, q)
        return self.plant.EvalBodyPoseInWorld(self._context, body)

    def elbow_position(self, q: np.ndarray) -> np.ndarray:
        return self.body_pose(q, self.elbow_body).translation()


def _desired_poses(log: RunLog, scenario: Scenario, dynamics: ArmDynamics,
                   samples: np.ndarray) -> list[RigidTransform]:
    """X_WE_desired at the given log samples: position from the log, rotation from the
    scenario's trajectory (the log holds no desired orientation)."""
    try:
        trajectory = make_trajectory(scenario.trajectory, dynamics.pose(scenario.initial_posture()))
    except ValueError:
        trajectory = None
    poses = []
    for i in samples:
        if trajectory is not None:
            R = trajectory.sample(float(log.t[i])).R_WE
        else:
            R = dynamics.pose(log.q[i]).rotation()
        poses.append(RigidTransform(R, log.p_WE_desired[i]))
    return poses


def _frames_in_window(frame_times: np.ndarray, start_s: float, end_s: float) -> np.ndarray:
    """Frames whose time lies in [start, end); at least the one nearest `start` if the window
    is shorter than a frame and overlaps the log."""
    frames = np.flatnonzero((frame_times >= start_s - 1e-9) & (frame_times < end_s - 1e-9))
    if frames.size == 0 and frame_times[0] <= end_s and start_s <= frame_times[-1]:
        frames = np.array([int(np.argmin(np.abs(frame_times - start_s)))])
    return frames


def _arrow_pose_at(arrow: _Arrow, q: np.ndarray, t: float, kinematics: _Kinematics,
                   basis: NullSpaceBasis) -> RigidTransform | None:
    dynamics, plant = kinematics.dynamics, kinematics.plant
    disturbance = arrow.disturbance
    if arrow.kind == "pulse":
        X_WB = kinematics.body_pose(q, plant.GetBodyByName(disturbance.body))
        unit = np.asarray(disturbance.force_W, float) / np.linalg.norm(disturbance.force_W)
        p_WBq = X_WB @ np.asarray(disturbance.p_BoBq_B, float)
        return arrow_pose(p_WBq - ARROW_STANDOFF_M * unit, unit)
    # A generalized force τ_applied: show the elbow acceleration it causes, J_elbow B⁻¹ τ_applied.
    J_elbow = dynamics.point_jacobian(q, kinematics.elbow_body.body_frame(), np.zeros(3))
    if isinstance(disturbance, NullSpaceTorque):
        # τ_applied = B Z w, so J_elbow B⁻¹ τ_applied = J_elbow Z w.
        Z = basis(dynamics.jacobian(q)[: basis.m])
        direction = J_elbow @ Z @ np.asarray(disturbance.acceleration, float)
    else:
        # The plant feels −τ_ext.
        B = dynamics.mass_matrix(q)
        direction = J_elbow @ np.linalg.solve(B, -np.asarray(disturbance.tau_ext, float))
    norm = np.linalg.norm(direction)
    if not norm > 1e-12:
        return None
    unit = direction / norm
    return arrow_pose(kinematics.elbow_position(q) - ARROW_STANDOFF_M * unit, unit)
