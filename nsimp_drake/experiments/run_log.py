"""The record of one simulation run: plain numpy arrays sampled at the control period.

A :class:`RunLog` holds N samples (typically one per 1 ms control step) of the
robot state, the commanded torque, the controller internals and the end-effector
positions, plus the list of disturbance windows and the wall-clock time of the run.
Shapes use ``n`` joints, an ``m``-dimensional task (6: position then orientation;
3: position only) and ``r = n − m`` null-space coordinates.

It saves to and loads from a ``.npz`` file with no pickled objects, and the round
trip is exact (float64 arrays are stored as they are). Files of the previous layout
(format 2, without E's orientation and the velocity limits) still load.
"""

from __future__ import annotations

import dataclasses
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from nsimp_drake.control.limits import LIMIT_NAMES
from nsimp_drake.experiments.run_status import RunStatus

__all__ = ["DisturbanceWindow", "RunLog"]

# Bumped if the .npz layout changes; load_npz refuses files it does not know.
_NPZ_FORMAT_VERSION = 3
# Older layouts load_npz still reads, and the fields they lack (left None).
_OLD_FORMATS = {2: ("quat_WE", "velocity_limits")}

# Fields that hold (N, ...) float arrays, in the order they are validated.
_TIME_SERIES_FIELDS = ("t", "q", "v", "tau", "gamma", "e_t", "e_v", "nu", "p_WE", "p_WE_desired",
                       "tau_ext", "tau_applied", "quat_WE")
_ARRAY_FIELDS = _TIME_SERIES_FIELDS + ("q_desired", "effort_limits", "position_limits",
                                       "velocity_limits")
# Fields that may be given as None, with a default derived from the others (quat_WE: none).
_OPTIONAL_FIELDS = ("tau_ext", "tau_applied", "effort_limits", "position_limits", "quat_WE",
                    "velocity_limits")


@dataclass(frozen=True)
class DisturbanceWindow:
    """A disturbance (e.g. a force pulse on a link) active on [start_s, end_s]."""

    name: str  # Label used in metrics and plots, e.g. "push_link4".
    start_s: float  # Time the disturbance starts [s].
    end_s: float  # Time it ends [s] (end_s ≥ start_s).


@dataclass(eq=False)
class RunLog:
    """One simulation run. All arrays are float64; N samples at the control period.

    Shapes: ``n`` joints, ``m`` task dimensions (6 or 3), ``r = n − m``.
    """

    scenario_name: str  # Name of the scenario that produced the run.
    t: np.ndarray  # (N,) sample times [s], strictly increasing.
    q: np.ndarray  # (N, n) joint positions [rad].
    v: np.ndarray  # (N, n) joint velocities [rad/s].
    tau: np.ndarray  # (N, n) commanded joint torque [N m].
    gamma: np.ndarray  # (N, n) disturbance estimate γ [N m].
    e_t: np.ndarray  # (N, m) task error [p_d − p_e; e_o] [m; rad], e_o = 2ε.
    e_v: np.ndarray  # (N, m) task velocity error v_d − v [m/s; rad/s].
    nu: np.ndarray  # (N, r) null-space velocity ν = Z# q̇ [rad/s].
    p_WE: np.ndarray  # (N, 3) actual end-effector position, from the simulated plant [m].
    p_WE_desired: np.ndarray  # (N, 3) desired end-effector position [m].
    q_desired: np.ndarray  # (n,) posture target q_d of the null-space impedance [rad].
    disturbances: list[DisturbanceWindow]  # Disturbance windows, any order.
    wall_time_s: float  # Wall-clock duration of the simulation [s].
    # (N, n) true external joint torque τ_ext of the disturbances [N m]; the plant
    # feels −τ_ext (seed convention). None means no disturbance: zeros.
    tau_ext: np.ndarray | None = None
    # (N, n) torque that reached the plant after delay and saturation [N m]; None: = tau.
    tau_applied: np.ndarray | None = None
    # (n,) the model's joint torque limits [N m], for counting saturation; None: unlimited.
    effort_limits: np.ndarray | None = None
    # (2, n) lower and upper joint position limits [rad]; None: unlimited.
    position_limits: np.ndarray | None = None
    # (N, 4) orientation of E in W, from the simulated plant, as a unit quaternion
    # [w, x, y, z]; None when unknown (logs of format 2).
    quat_WE: np.ndarray | None = None
    # (n,) joint speed limits |q̇_i| ≤ limit [rad/s]; None: unlimited.
    velocity_limits: np.ndarray | None = None
    # How the run ended: completed, or tripped / failed / interrupted with the log up to then.
    status: RunStatus = field(default_factory=RunStatus)
    # (N, len(LIMIT_NAMES)) how much each of the controller's own limits acted per step
    # [N m], in the order of control.limits.LIMIT_NAMES; None for a controller without them.
    limit_activity: np.ndarray | None = None

    def __post_init__(self) -> None:
        self.scenario_name = str(self.scenario_name)
        for name in _ARRAY_FIELDS:
            value = getattr(self, name)
            if value is None and name in _OPTIONAL_FIELDS:
                continue
            setattr(self, name, np.asarray(value, dtype=np.float64))
        if self.tau_ext is None:
            self.tau_ext = np.zeros_like(self.tau)
        if self.tau_applied is None:
            self.tau_applied = self.tau.copy()
        if self.effort_limits is None:
            self.effort_limits = np.full(self.tau.shape[1], np.inf)
        if self.position_limits is None:
            n = self.q.shape[1]
            self.position_limits = np.vstack((np.full(n, -np.inf), np.full(n, np.inf)))
        if self.velocity_limits is None:
            self.velocity_limits = np.full(self.q.shape[1], np.inf)
        self.disturbances = [
            d if isinstance(d, DisturbanceWindow) else DisturbanceWindow(*d) for d in self.disturbances
        ]
        self.disturbances = [
            DisturbanceWindow(str(d.name), float(d.start_s), float(d.end_s)) for d in self.disturbances
        ]
        self.wall_time_s = float(self.wall_time_s)
        if self.limit_activity is not None:
            self.limit_activity = np.asarray(self.limit_activity, dtype=np.float64)
        self.validate()

    # ------------------------------------------------------------------ sizes
    @property
    def N(self) -> int:
        """Number of samples."""
        return int(self.t.shape[0])

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.q.shape[1])

    @property
    def m(self) -> int:
        """Task dimension: 6 (position and orientation) or 3 (position only)."""
        return int(self.e_t.shape[1])

    @property
    def r(self) -> int:
        """Null-space dimension r = n − m."""
        return int(self.nu.shape[1])

    # ------------------------------------------------------------- validation
    def validate(self) -> None:
        """Check every field's shape (and basic sanity); raise ValueError naming the field."""
        t = self.t
        if t.ndim != 1 or t.shape[0] < 1:
            raise ValueError(f"RunLog.t has shape {t.shape}, expected (N,) with N ≥ 1")
        if not np.all(np.isfinite(t)):
            raise ValueError("RunLog.t contains non-finite values")
        if t.shape[0] > 1 and not np.all(np.diff(t) > 0.0):
            raise ValueError("RunLog.t must be strictly increasing")
        N = t.shape[0]
        if self.q.ndim != 2 or self.q.shape[0] != N or self.q.shape[1] < 1:
            raise ValueError(f"RunLog.q has shape {self.q.shape}, expected (N, n) = ({N}, n)")
        n = self.q.shape[1]
        if self.e_t.ndim != 2 or self.e_t.shape[0] != N or self.e_t.shape[1] not in (3, 6):
            raise ValueError(f"RunLog.e_t has shape {self.e_t.shape}, expected (N, m) = ({N}, 6) or ({N}, 3)")
        m = self.e_t.shape[1]
        if n < m:
            raise ValueError(f"RunLog.q has n = {n} joints, fewer than the task dimension m = {m}")
        r = n - m
        expected = {
            "v": (N, n),
            "tau": (N, n),
            "gamma": (N, n),
            "tau_ext": (N, n),
            "tau_applied": (N, n),
            "effort_limits": (n,),
            "position_limits": (2, n),
            "velocity_limits": (n,),
            "e_v": (N, m),
            "nu": (N, r),
            "p_WE": (N, 3),
            "p_WE_desired": (N, 3),
            "q_desired": (n,),
        }
        meaning = {
            "v": "(N, n)",
            "tau": "(N, n)",
            "gamma": "(N, n)",
            "tau_ext": "(N, n)",
            "tau_applied": "(N, n)",
            "effort_limits": "(n,)",
            "position_limits": "(2, n)",
            "velocity_limits": "(n,)",
            "e_v": "(N, m)",
            "nu": "(N, r) with r = n − m",
            "p_WE": "(N, 3)",
            "p_WE_desired": "(N, 3)",
            "q_desired": "(n,)",
        }
        if self.quat_WE is not None:
            expected["quat_WE"] = (N, 4)
            meaning["quat_WE"] = "(N, 4)"
        for name, shape in expected.items():
            actual = getattr(self, name).shape
            if actual != shape:
                raise ValueError(f"RunLog.{name} has shape {actual}, expected {meaning[name]} = {shape}")
        limits = len(LIMIT_NAMES)
        if self.limit_activity is not None and self.limit_activity.shape != (N, limits):
            raise ValueError(f"RunLog.limit_activity has shape {self.limit_activity.shape}, "
                             f"expected (N, {limits}) = ({N}, {limits})")
        for i, d in enumerate(self.disturbances):
            if not (np.isfinite(d.start_s) and np.isfinite(d.end_s)) or d.end_s < d.start_s:
                raise ValueError(
                    f"RunLog.disturbances[{i}] ({d.name!r}) has start_s = {d.start_s}, end_s = {d.end_s};"
                    " expected finite values with end_s ≥ start_s"
                )
        if not np.isfinite(self.wall_time_s) or self.wall_time_s < 0.0:
            raise ValueError(f"RunLog.wall_time_s is {self.wall_time_s}, expected a finite value ≥ 0")

    # ------------------------------------------------------------ derived data
    def position_error_norm(self) -> np.ndarray:
        """(N,) ‖p_d − p_e‖ = ‖e_t[:, :3]‖ [m]."""
        return np.linalg.norm(self.e_t[:, :3], axis=1)

    def orientation_error_angle(self) -> np.ndarray | None:
        """(N,) rotation-error angle θ = 2 asin(min(1, ‖e_o‖/2)) [rad], e_o = e_t[:, 3:6].

        Since e_o = 2ε with ‖ε‖ = sin(θ/2), this inverts it exactly for θ ∈ [0, π].
        None for a position-only task (m = 3): no orientation is tracked, so there is no
        orientation error (see `orientation_drift_angle` for how far the hand turns).
        """
        if self.m < 6:
            return None
        half_norm = np.linalg.norm(self.e_t[:, 3:6], axis=1) / 2.0
        return 2.0 * np.arcsin(np.minimum(1.0, half_norm))

    def orientation_drift_angle(self) -> np.ndarray | None:
        """(N,) angle [rad] E has turned from its orientation at the first sample: the angle of
        R_WE(t) R_WE(t0)ᵀ, 2 atan2(‖vec(q₀* q)‖, |w(q₀* q)|) for the unit quaternions q of
        `quat_WE` (either sign). None when the log has no orientation (format 2)."""
        if self.quat_WE is None:
            return None
        q = self.quat_WE / np.linalg.norm(self.quat_WE, axis=1, keepdims=True)
        w0, v0 = q[0, 0], q[0, 1:]
        # q₀* q = [w0 w + v0·v, w0 v − w v0 − v0 × v].
        w = w0 * q[:, 0] + q[:, 1:] @ v0
        v = w0 * q[:, 1:] - np.outer(q[:, 0], v0) - np.cross(v0, q[:, 1:])
        return 2.0 * np.arctan2(np.linalg.norm(v, axis=1), np.abs(w))

    # --------------------------------------------------------------------- io
    def save_npz(self, path: str | Path) -> Path:
        """Write the log to ``path`` (.npz, compressed, no pickle: what np.load reads).
        Returns the path written.

        The file is written at exactly ``path`` (numpy's automatic ``.npz`` suffix is not added).
        """
        self.validate()
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        arrays = {name: getattr(self, name) for name in _ARRAY_FIELDS
                  if getattr(self, name) is not None}
        arrays["format_version"] = np.array(_NPZ_FORMAT_VERSION, dtype=np.int64)
        arrays["scenario_name"] = np.array(self.scenario_name, dtype=np.str_)
        arrays["wall_time_s"] = np.array(self.wall_time_s, dtype=np.float64)
        arrays["disturbance_names"] = np.array([d.name for d in self.disturbances], dtype=np.str_).reshape(-1)
        arrays["disturbance_starts_s"] = np.array([d.start_s for d in self.disturbances], dtype=np.float64)
        arrays["disturbance_ends_s"] = np.array([d.end_s for d in self.disturbances], dtype=np.float64)
        status = self.status
        arrays["status"] = np.array([status.state, status.reason, status.joint or "",
                                     status.signal or ""], dtype=np.str_)
        arrays["status_time_s"] = np.array(np.nan if status.time_s is None else status.time_s)
        if self.limit_activity is not None:
            arrays["limit_activity"] = self.limit_activity
        # np.savez_compressed's zlib level 6 took 0.5 s for a 25.5 s run; level 1 takes
        # 0.3 s and the file is as small (1 % larger): sampled floats barely compress.
        with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED, compresslevel=1) as archive:
            for name, value in arrays.items():
                with archive.open(name + ".npy", "w", force_zip64=True) as stream:
                    np.lib.format.write_array(stream, np.asanyarray(value), allow_pickle=False)
        return path

    @classmethod
    def load_npz(cls, path: str | Path) -> RunLog:
        """Read a log written by :meth:`save_npz` (pickled objects are refused)."""
        with np.load(Path(path), allow_pickle=False) as data:
            version = int(data["format_version"]) if "format_version" in data else None
            if version != _NPZ_FORMAT_VERSION and version not in _OLD_FORMATS:
                raise ValueError(f"{path}: RunLog npz format_version {version}, expected "
                                 f"{_NPZ_FORMAT_VERSION} (or one of {sorted(_OLD_FORMATS)})")
            absent = _OLD_FORMATS.get(version, ())
            kwargs = {name: data.get(name) for name in _ARRAY_FIELDS}
            missing = [name for name in _ARRAY_FIELDS
                       if kwargs[name] is None and name not in absent and name != "quat_WE"]
            if missing:
                raise ValueError(f"{path}: RunLog npz lacks {', '.join(missing)}")
            names = data["disturbance_names"]
            starts = data["disturbance_starts_s"]
            ends = data["disturbance_ends_s"]
            disturbances = [
                DisturbanceWindow(str(name), float(start), float(end))
                for name, start, end in zip(names, starts, ends, strict=True)
            ]
            status = RunStatus()
            if "status" in data:  # absent from logs written before runs had a status
                state, reason, joint, signal = (str(x) for x in data["status"])
                time_s = float(data["status_time_s"][()])
                status = RunStatus(state, reason, None if np.isnan(time_s) else time_s,
                                   joint or None, signal or None)
            return cls(
                status=status,
                limit_activity=data["limit_activity"] if "limit_activity" in data else None,
                scenario_name=str(data["scenario_name"][()]),
                disturbances=disturbances,
                wall_time_s=float(data["wall_time_s"][()]),
                **kwargs,
            )

    def replace(self, **changes) -> RunLog:
        """A copy with some fields replaced (validated)."""
        return dataclasses.replace(self, **changes)
