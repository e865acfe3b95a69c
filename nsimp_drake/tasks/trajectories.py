"""Analytic end-effector pose trajectories (pure math, no Drake systems).

The main class is :class:`WaypointPoseTrajectory`. It moves through a closed
polyline of waypoints (start -> w1 -> ... -> wN -> start), one or more laps.
Each move goes from rest to rest. The position follows a straight line and
the orientation turns about one fixed world axis, and both use the same
quintic (minimum-jerk) time scaling

    s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5,   tau = (t - t_i) / T  in [0, 1],

so s' = s'' = 0 at both ends of every segment. The path turns sharply at the
corners (by 90 degrees or more with the default waypoints). Velocity and
acceleration are still given exactly in closed form and are continuous
everywhere: at each corner both are zero.

Notation (Drake monogram): ``p_WE`` is the position of the end-effector
frame E in the world frame W, ``R_WE`` its orientation, ``V_WE = [w_WE; v_WE]``
its spatial velocity in W, and ``A_WE = [alpha_WE; a_WE]`` the time derivative
of ``V_WE`` in W. Units are SI: m, rad, s.
"""

# NOTE: no `from __future__ import annotations` here. pydrake's yaml_load_typed
# reads the dataclass field annotations as real types, and that import would
# turn them into strings.
import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from nsimp_drake.control.orientation import axis_angle_matrices
from nsimp_drake.tasks.hold_pose import ConstantPoseTrajectory, HoldPoseConfig
from nsimp_drake.tasks.pose_sample import PoseSample, PoseSamples, sample_poses
from nsimp_drake.validation import (
    FieldError,
    check_integer,
    check_number,
    check_vector,
    field_path,
)

__all__ = [
    "Waypoint",
    "WaypointTrajectoryConfig",
    "WaypointPoseTrajectory",
    "quintic_time_scaling",
    "sample_path",
    "make_trajectory",
]

# Peak of ds/dtau for the quintic time scaling, reached at tau = 0.5.
_QUINTIC_PEAK_RATE = 1.875
# Peak of |d^2s/dtau^2| for the quintic time scaling, 10 / sqrt(3),
# reached at tau = 0.5 -+ sqrt(3) / 6.
_QUINTIC_PEAK_ACCEL = 10.0 / math.sqrt(3.0)


@dataclass
class Waypoint:
    """One waypoint, given as an offset from the start pose of E.

    The waypoint's pose is ``p_WE = p_WE_start + position_offset_W`` and
    ``R_WE = RotationMatrix(RollPitchYaw(rpy_offset_W)) @ R_WE_start``.
    So the orientation offset is a rotation in the world frame, applied on
    the left of the start orientation.
    """

    # Position offset from the start position of E, expressed in W [m], 3 entries.
    position_offset_W: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    # Roll-pitch-yaw of the world-frame rotation applied to R_WE_start [rad], 3 entries.
    rpy_offset_W: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])


def _default_waypoints() -> list[Waypoint]:
    # A 3-D closed path inside a +-0.2 m box around the start position. The
    # corners turn by 66-117 degrees and the moves go along x, y and z. Every
    # segment, including the way back to the start, is at least 0.2 m long,
    # so with 1.2 s per segment each one reaches >= 0.3125 m/s. The
    # orientation offsets are 0.2-0.4 rad about different world axes.
    return [
        Waypoint([0.00, 0.20, 0.00], [0.30, 0.00, 0.00]),
        Waypoint([0.00, 0.20, 0.20], [0.00, 0.30, 0.00]),
        Waypoint([-0.20, 0.10, 0.10], [0.00, 0.00, 0.40]),
        Waypoint([-0.20, -0.20, 0.10], [-0.25, 0.00, 0.25]),
        Waypoint([0.00, -0.20, 0.20], [0.00, -0.30, 0.20]),
        Waypoint([0.00, -0.20, -0.05], [0.20, 0.20, -0.20]),
    ]


@dataclass
class WaypointTrajectoryConfig:
    """Settings for :class:`WaypointPoseTrajectory`. They can be loaded from YAML.

    Load with ``pydrake.common.yaml.yaml_load_typed(schema=
    WaypointTrajectoryConfig, data=...)``. Fields missing from the YAML keep
    their defaults; unknown keys are an error. ``yaml_load_typed`` does not
    check values, so call :meth:`validate` after loading (the trajectory's
    constructor does this too).

    The defaults: 6 waypoints, laps = 2, giving 7 segments per lap and
    0.5 + 2 * 7 * 1.2 = 17.3 s in total. The peak linear speed is about
    0.47 m/s, and the sharpest corner turns by about 117 degrees.
    """

    # Waypoints w1..wN, as offsets from the start pose (see Waypoint). The
    # start pose is the implicit waypoint 0, and every lap ends back at it.
    waypoints: list[Waypoint] = field(default_factory=_default_waypoints)
    # Duration of each waypoint-to-waypoint move, rest to rest [s], > 0.
    segment_duration_s: float = 1.2
    # Time spent holding still at the start pose before the first move [s], >= 0.
    start_hold_s: float = 0.5
    # Number of times the closed loop start -> w1 -> ... -> wN -> start is traversed, >= 1.
    laps: int = 2

    def validate(self, path: str = "trajectory") -> None:
        """Raise FieldError, naming the field and its allowed range, if a value is invalid."""
        waypoints = field_path(path, "waypoints")
        if not isinstance(self.waypoints, list) or len(self.waypoints) == 0:
            raise FieldError(waypoints, "a non-empty list of Waypoint", self.waypoints)
        for k, wp in enumerate(self.waypoints):
            if not isinstance(wp, Waypoint):
                raise FieldError(field_path(waypoints, k), "a Waypoint", type(wp).__name__)
            check_vector(field_path(field_path(waypoints, k), "position_offset_W"),
                         wp.position_offset_W, 3, unit="m")
            check_vector(field_path(field_path(waypoints, k), "rpy_offset_W"), wp.rpy_offset_W, 3,
                         unit="rad")
        check_number(field_path(path, "segment_duration_s"), self.segment_duration_s, 0.0,
                     low_open=True, unit="s")
        check_number(field_path(path, "start_hold_s"), self.start_hold_s, 0.0, unit="s")
        check_integer(field_path(path, "laps"), self.laps, 1)


def quintic_time_scaling(tau: float) -> tuple[float, float, float]:
    """Minimum-jerk scaling s and its derivatives with respect to tau.

    Args:
        tau: normalized time, clamped to [0, 1] [-]; or an array of them.

    Returns:
        (s, ds/dtau, d2s/dtau2), where s goes from 0 to 1 and both
        derivatives are zero at tau = 0 and tau = 1 (arrays for an array).
    """
    tau = (np.clip(tau, 0.0, 1.0) if isinstance(tau, np.ndarray)
           else min(max(float(tau), 0.0), 1.0))
    t2 = tau * tau
    t3 = t2 * tau
    s = t3 * (10.0 + tau * (-15.0 + 6.0 * tau))
    ds = 30.0 * t2 * (1.0 - tau) ** 2
    dds = 60.0 * tau * (1.0 + tau * (-3.0 + 2.0 * tau))
    return s, ds, dds


@dataclass(frozen=True)
class _Segment:
    p_start: np.ndarray  # (3,) [m]
    dp: np.ndarray  # (3,) p_end - p_start [m]
    R_start: RotationMatrix
    axis_W: np.ndarray  # (3,) unit axis of R_end R_start^T, in W
    angle: float  # [rad], in [0, pi]
    # [θ k; Δp] (6,), Drake-ordered: the spatial velocity per unit rate of the time scaling
    # s, so that V = ṡ rate_W and A = s̈ rate_W.
    rate_W: np.ndarray


class WaypointPoseTrajectory:
    """A rest-to-rest pose trajectory through a closed loop of waypoints.

    The timeline, with T = ``segment_duration_s`` and n = N + 1 segments per
    lap for N waypoints:

    * ``0 <= t <= start_time()``: hold ``X_WE_start`` (V = A = 0).
    * Segment j (j = 0 .. laps * n - 1) runs over
      ``[start_time() + j T, start_time() + (j + 1) T]``. It goes from
      waypoint ``j mod n`` to waypoint ``(j + 1) mod n`` (waypoint 0 is the
      start pose). The position moves in a straight line,
      ``p = p_i + s (p_{i+1} - p_i)``. The orientation turns about a fixed
      world axis, ``R = exp(s theta k) R_i``, where (k, theta) is the
      axis-angle of ``R_{i+1} R_i^T``. So ``w_W = s_dot theta k`` and
      ``alpha_W = s_ddot theta k``.
    * ``t >= end_time()``: hold the final pose, which is the start pose again
      (V = A = 0).
    """

    def __init__(self, config: WaypointTrajectoryConfig, X_WE_start: RigidTransform):
        """Build the trajectory.

        Args:
            config: trajectory settings. They are checked with
                ``config.validate()``, and a deep copy is kept.
            X_WE_start: start pose of E in W. This is waypoint 0, and the
                offsets of every waypoint are taken from it.

        Raises:
            ValueError: if the config is invalid.
        """
        config.validate()
        self._config = dataclasses.replace(
            config, waypoints=[dataclasses.replace(w) for w in config.waypoints]
        )
        self._X_WE_start = RigidTransform(X_WE_start)
        p0 = np.asarray(X_WE_start.translation(), dtype=float).copy()
        R0 = X_WE_start.rotation()

        poses = [RigidTransform(R0, p0)]
        for wp in config.waypoints:
            p = p0 + np.asarray(wp.position_offset_W, dtype=float)
            R = RotationMatrix(RollPitchYaw(np.asarray(wp.rpy_offset_W, dtype=float))) @ R0
            poses.append(RigidTransform(R, p))
        self._waypoint_poses = poses

        segments = []
        n = len(poses)
        for i in range(n):
            X_a = poses[i]
            X_b = poses[(i + 1) % n]
            R_a = X_a.rotation()
            R_b = X_b.rotation()
            aa = (R_b @ R_a.inverse()).ToAngleAxis()
            angle = float(aa.angle())
            axis = np.asarray(aa.axis(), dtype=float).copy()
            if not (angle > 0.0) or not np.all(np.isfinite(axis)):
                angle = 0.0
                axis = np.array([1.0, 0.0, 0.0])
            segments.append(
                _Segment(
                    p_start=X_a.translation().copy(),
                    dp=X_b.translation() - X_a.translation(),
                    R_start=R_a,
                    axis_W=axis,
                    angle=angle,
                    rate_W=np.concatenate((angle * axis, X_b.translation() - X_a.translation())),
                )
            )
        self._segments = segments
        # The segments as arrays (p_start, dp, R_start, axis_W, angle), for `sample_many`.
        self._stacked_segments = tuple(np.array(values) for values in zip(*(
            (seg.p_start, seg.dp, seg.R_start.matrix(), seg.axis_W, seg.angle) for seg in segments)))
        self._T = float(config.segment_duration_s)
        self._t_start = float(config.start_hold_s)
        self._num_segments_total = int(config.laps) * len(segments)
        self._t_end = self._t_start + self._num_segments_total * self._T

    # ----- timing -------------------------------------------------------------

    def config(self) -> WaypointTrajectoryConfig:
        """A deep copy of the config (already validated)."""
        return dataclasses.replace(
            self._config, waypoints=[dataclasses.replace(w) for w in self._config.waypoints]
        )

    def X_WE_start(self) -> RigidTransform:
        """Start pose of E in W (waypoint 0)."""
        return RigidTransform(self._X_WE_start)

    def start_time(self) -> float:
        """Time at which the motion starts, the end of the start hold [s]."""
        return self._t_start

    def end_time(self) -> float:
        """Time at which the motion ends; after it the final pose is held [s]."""
        return self._t_end

    def duration(self) -> float:
        """Total length of the trajectory from t = 0, equal to end_time() [s]."""
        return self._t_end

    def segment_duration(self) -> float:
        """Duration of one waypoint-to-waypoint move [s]."""
        return self._T

    def num_segments_per_lap(self) -> int:
        """Number of moves per lap, N waypoints + 1 (the move back to the start)."""
        return len(self._segments)

    def num_laps(self) -> int:
        """Number of laps of the closed loop."""
        return int(self._config.laps)

    def corner_times(self) -> np.ndarray:
        """Times when E is at rest on a waypoint [s], shape (laps * n + 1,).

        Entry j is ``start_time() + j * T``. The pose then is
        ``waypoint_poses()[j % n]``, where n = num_segments_per_lap(). The
        first entry is start_time() and the last is end_time(). Both are at
        the start pose.
        """
        return self._t_start + self._T * np.arange(self._num_segments_total + 1)

    def lap_end_times(self) -> np.ndarray:
        """Times when each lap ends and E is back at the start pose [s], shape (laps,)."""
        n = len(self._segments)
        return self._t_start + self._T * n * np.arange(1, int(self._config.laps) + 1)

    def waypoint_poses(self) -> list[RigidTransform]:
        """Poses of waypoints 0..N in W, where waypoint 0 is the start pose (copies)."""
        return [RigidTransform(X) for X in self._waypoint_poses]

    # ----- analytic bounds ----------------------------------------------------

    def peak_linear_speed(self) -> float:
        """Largest |v_WE| over the whole trajectory [m/s], equal to 1.875 * max_i L_i / T."""
        L = max(float(np.linalg.norm(seg.dp)) for seg in self._segments)
        return _QUINTIC_PEAK_RATE * L / self._T

    def peak_angular_speed(self) -> float:
        """Largest |w_WE| over the whole trajectory [rad/s], equal to 1.875 * max_i theta_i / T."""
        theta = max(seg.angle for seg in self._segments)
        return _QUINTIC_PEAK_RATE * theta / self._T

    def peak_linear_acceleration(self) -> float:
        """Largest |a_WE| over the whole trajectory [m/s^2], (10 / sqrt 3) * max_i L_i / T^2."""
        L = max(float(np.linalg.norm(seg.dp)) for seg in self._segments)
        return _QUINTIC_PEAK_ACCEL * L / self._T**2

    def peak_angular_acceleration(self) -> float:
        """Largest |alpha_WE| over the whole trajectory [rad/s^2], (10 / sqrt 3) * max theta_i / T^2."""
        theta = max(seg.angle for seg in self._segments)
        return _QUINTIC_PEAK_ACCEL * theta / self._T**2

    # ----- evaluation ---------------------------------------------------------

    def sample(self, t: float) -> PoseSample:
        """The desired pose, spatial velocity and spatial acceleration at time t [s].

        Before start_time() this is the start pose, and after end_time() the
        final pose (also the start pose). Both holds have zero velocity and
        acceleration.
        """
        t = float(t)
        if not math.isfinite(t):
            raise ValueError(f"t must be finite, got {t}")
        if t <= self._t_start or t >= self._t_end:
            # The start pose, which is also the final one, at rest.
            X = self._waypoint_poses[0 if t <= self._t_start else
                                     self._num_segments_total % len(self._segments)]
            return PoseSample(X.translation().copy(), X.rotation(), np.zeros(6), np.zeros(6))

        u = (t - self._t_start) / self._T
        j = min(int(u), self._num_segments_total - 1)  # u > 0: int is floor
        seg = self._segments[j % len(self._segments)]
        s, ds_dtau, d2s_dtau2 = quintic_time_scaling(u - j)
        R = seg.R_start
        if seg.angle > 0.0:
            R = RotationMatrix(AngleAxis(s * seg.angle, seg.axis_W)) @ R
        return PoseSample(p_WE=seg.p_start + s * seg.dp, R_WE=R,
                          V_WE=(ds_dtau / self._T) * seg.rate_W,
                          A_WE=(d2s_dtau2 / (self._T * self._T)) * seg.rate_W)

    def sample_many(self, times) -> PoseSamples:
        """`sample` at each of `times` [s] (k,), vectorized: the same values to rounding."""
        t = np.atleast_1d(np.asarray(times, dtype=float))
        if not np.all(np.isfinite(t)):
            raise ValueError(f"times must be finite, got {t}")
        u = (t - self._t_start) / self._T
        j = np.clip(np.floor(u), 0, self._num_segments_total - 1).astype(np.intp)
        s, ds_dtau, d2s_dtau2 = quintic_time_scaling(u - j)
        s_dot, s_ddot = ds_dtau / self._T, d2s_dtau2 / (self._T * self._T)
        i = j % len(self._segments)
        p_start, dp, R_start, axis, angle = (stacked[i] for stacked in self._stacked_segments)
        # A zero angle gives exp(0) = I exactly, so R = R_start and ω = α = 0, as in `sample`.
        R = axis_angle_matrices(axis, s * angle) @ R_start
        w = angle[:, None] * axis
        p = p_start + s[:, None] * dp
        V = np.concatenate((s_dot[:, None] * w, s_dot[:, None] * dp), axis=1)
        A = np.concatenate((s_ddot[:, None] * w, s_ddot[:, None] * dp), axis=1)
        # The holds, exactly as `sample` gives them: the start pose, which is also the final one.
        hold = (t <= self._t_start) | (t >= self._t_end)
        X = self._waypoint_poses[self._num_segments_total % len(self._segments)]
        p[hold], R[hold], V[hold], A[hold] = X.translation(), X.rotation().matrix(), 0.0, 0.0
        return PoseSamples(p, R, V, A)


def sample_path(traj: WaypointPoseTrajectory, times) -> np.ndarray:
    """Positions p_WE [m] at the given times [s], as an array of shape (len(times), 3)."""
    return sample_poses(traj, times).p_WE


def make_trajectory(config: "WaypointTrajectoryConfig | HoldPoseConfig", X_WE_start: RigidTransform):
    """The trajectory object a config describes, starting from the pose X_WE_start."""
    if isinstance(config, HoldPoseConfig):
        return ConstantPoseTrajectory(config, X_WE_start)
    return WaypointPoseTrajectory(config, X_WE_start)
