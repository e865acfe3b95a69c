"""Scalar metrics of one run. Each metric is defined once, in its function's docstring.

:func:`compute_metrics` gathers them into a dict (the keys below), and
:func:`metric_definitions` returns the definitions as text (for the README).

Notation: ``e_p = p_d − p_e = e_t[:, :3]`` is the position error [m], ``θ`` the
rotation-error angle recovered from ``e_o = e_t[:, 3:6] = 2ε`` (see
:meth:`RunLog.orientation_error_angle`; a position-only task, m = 3, has none, and
reports how far the hand turns instead), ``ν`` the null-space velocity [rad/s] along a
unit-norm null-space basis, ``τ`` the commanded torque [N m]. "Metrics window" means
the samples with ``t ≥ metrics_start_s`` (to skip the initial transient).

Disturbance metrics come from `disturbance_metrics.disturbance_details`: per disturbance,
over its *look window* (see there).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from nsimp_drake.control.limits import LIMIT_NAMES
from nsimp_drake.experiments.disturbance_metrics import disturbance_details
from nsimp_drake.experiments.run_log import RunLog
from nsimp_drake.experiments.run_status import RunStatus

__all__ = ["compute_metrics", "metric_definitions", "write_metrics_json"]

# --------------------------------------------------------------------------- helpers
def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x)))) if x.size else 0.0


def _metrics_mask(log: RunLog, metrics_start_s: float) -> np.ndarray:
    t0, t1 = float(log.t[0]), float(log.t[-1])
    if not (np.isfinite(metrics_start_s) and t0 <= metrics_start_s <= t1):
        raise ValueError(
            f"metrics_start_s = {metrics_start_s} is outside the log's time span [{t0}, {t1}] s"
        )
    return log.t >= metrics_start_s


# --------------------------------------------------------------------------- metrics
def rms_position_error_m(log: RunLog, metrics_start_s: float) -> float:
    """RMS over the metrics window of ‖p_d − p_e‖ [m]: sqrt(mean_k ‖e_p,k‖²)."""
    return _rms(log.position_error_norm()[_metrics_mask(log, metrics_start_s)])


def peak_position_error_m(log: RunLog, metrics_start_s: float) -> float:
    """Max over the metrics window of ‖p_d − p_e‖ [m]."""
    return float(np.max(log.position_error_norm()[_metrics_mask(log, metrics_start_s)]))


def rms_orientation_error_rad(log: RunLog, metrics_start_s: float) -> float | None:
    """RMS over the metrics window of the rotation-error angle θ = 2 asin(min(1, ‖e_o‖/2)) [rad]; None (null) for a position-only task (m = 3), which tracks no orientation: see orientation_drift_rad."""
    angle = log.orientation_error_angle()
    if angle is None:
        return None
    return _rms(angle[_metrics_mask(log, metrics_start_s)])


def orientation_drift_rad(log: RunLog) -> float | None:
    """For a position-only task (m = 3): max over the whole log of the angle E has turned from its orientation at the first sample [rad] (the angle of R_WE(t) R_WE(t0)ᵀ); None (null) for m = 6, whose orientation is tracked (see rms_orientation_error_rad), and for logs without E's orientation."""
    angle = log.orientation_drift_angle()
    if log.m == 6 or angle is None:
        return None
    return float(np.max(angle))


def settling_time_s(details: list[dict[str, Any]]) -> float | None:
    """Max over disturbances of the settling time [s] (see below); None if any did not settle, or if there are no disturbances.

    Per disturbance: the time from its start until ‖e_p‖ last leaves the band
    max(0.5 mm, 2 × 95th percentile of ‖e_p‖ over the second before the start) — i.e. the
    time after which ‖e_p‖ stays inside the band — looking up to the next disturbance's start
    or the end of the log; crossings are interpolated linearly between samples. 0 if ‖e_p‖
    never leaves the band; None (not settled) if it is outside at the end of its look window.
    With less than 1 s of history the baseline is what there is (band = 0.5 mm if < 5 samples).
    """
    if not details or any(d["settling_time_s"] is None for d in details):
        return None
    return float(max(d["settling_time_s"] for d in details))


def max_ee_deviation_during_disturbance_m(details: list[dict[str, Any]]) -> float | None:
    """Max over disturbances of the max ‖p_d − p_e‖ [m] in its look window [start, next start or end of log]; None without disturbances."""
    values = [d["max_ee_deviation_m"] for d in details if d["max_ee_deviation_m"] is not None]
    return float(max(values)) if values else None


def max_nullspace_deflection_rad(details: list[dict[str, Any]]) -> float | None:
    """Max over disturbances of max_t ‖∫_{start}^{t} ν dt‖ (trapezoid) [rad], over its look window cut 1 s after it ends; None without disturbances.

    ν is the velocity along a unit-norm null-space basis, so this is the null-space
    displacement caused by the disturbance, in rad of joint-space motion.
    """
    values = [d["max_nullspace_deflection_rad"] for d in details if d["max_nullspace_deflection_rad"] is not None]
    return float(max(values)) if values else None


def realtime_factor(log: RunLog) -> float | None:
    """(t[-1] − t[0]) / wall_time_s: simulated seconds per wall-clock second (> 1 is faster than real time); None if wall_time_s is 0."""
    if log.wall_time_s <= 0.0:
        return None
    return float((log.t[-1] - log.t[0]) / log.wall_time_s)


def torque_smoothness_Nm(log: RunLog) -> float | None:
    """Mean over all control steps of the whole log of ‖τ_{k+1} − τ_k‖ [N m per step]; None if N < 2."""
    if log.N < 2:
        return None
    return float(np.mean(np.linalg.norm(np.diff(log.tau, axis=0), axis=1)))


def rms_nu(log: RunLog, metrics_start_s: float) -> float:
    """RMS over the metrics window of ‖ν‖ [rad/s]."""
    return _rms(np.linalg.norm(log.nu[_metrics_mask(log, metrics_start_s)], axis=1))


STEADY_WINDOW_S = 0.5  # The steady offset is read over the last this-many seconds.


def steady_offset_m(log: RunLog) -> float | None:
    """Mean ‖p_d − p_e‖ [m] over the last 0.5 s of the log (the tasks end holding still);
    None for a run that stopped early, which never reached that final hold."""
    if not log.status.completed:
        return None
    error = log.position_error_norm()
    return float(np.mean(error[log.t >= log.t[-1] - STEADY_WINDOW_S]))


def min_joint_limit_margin_rad(log: RunLog) -> float | None:
    """Smallest distance of any joint to its position limits over the whole log [rad]; None if unlimited."""
    lower, upper = log.position_limits
    margin = float(np.min(np.minimum(log.q - lower, upper - log.q)))
    return margin if np.isfinite(margin) else None


def max_joint_speed_fraction(log: RunLog) -> float | None:
    """Max over the whole log and all joints of |q̇_i| / q̇_max,i, the fraction of each joint's speed limit used [-]; None if no joint has a speed limit."""
    limited = np.isfinite(log.velocity_limits)
    if not np.any(limited):
        return None
    return float(np.max(np.abs(log.v[:, limited]) / log.velocity_limits[limited]))


def saturation_count(log: RunLog) -> int:
    """Number of control steps in which the commanded torque exceeds a joint's limit on any joint.

    Counted on the command, so with the limits off it says how often they would have bitten.
    """
    return int(np.count_nonzero(np.any(np.abs(log.tau) > log.effort_limits, axis=1)))


def max_joint_torque_Nm(log: RunLog) -> float:
    """Max over the whole log and all joints of |τ_i| [N m]."""
    return float(np.max(np.abs(log.tau)))


def peak_torque_fraction(log: RunLog) -> float | None:
    """Max over the whole log and all joints of |τ_i| / τ_max,i: the commanded torque's use of each joint's effort limit (1 = at the limit); None if the limits are unknown."""
    limits = np.asarray(log.effort_limits, float)
    if not np.all(np.isfinite(limits)) or np.any(limits <= 0.0):
        return None
    return float(np.max(np.abs(log.tau) / limits))


LIMIT_ACTIVITY_FLOOR_NM = 1e-9  # A limit "acted" in a step if it moved the command by more.


def limits(log: RunLog) -> dict[str, dict[str, float]] | None:
    """What each of the controller's own limits did: for `torque_saturation`, `torque_rate`,
    `joint_limit_avoidance` and `velocity_damping`, `steps` (the control steps in which it
    moved the command by more than 1e-9 N m) and `largest_Nm` (the most it did in one step,
    on any joint: the largest clip for saturation and rate, the largest torque added for
    avoidance, through the null space, and for velocity damping) [N m]; None for a
    controller without them."""
    if log.limit_activity is None:
        return None
    return {name: {"steps": int(np.count_nonzero(column > LIMIT_ACTIVITY_FLOOR_NM)),
                   "largest_Nm": float(np.max(column))}
            for name, column in zip(LIMIT_NAMES, log.limit_activity.T, strict=True)}


# Key → the function whose docstring defines it (in the order of compute_metrics' output).
_METRIC_FUNCTIONS: dict[str, Callable[..., Any]] = {
    "rms_position_error_m": rms_position_error_m,
    "peak_position_error_m": peak_position_error_m,
    "rms_orientation_error_rad": rms_orientation_error_rad,
    "orientation_drift_rad": orientation_drift_rad,
    "settling_time_s": settling_time_s,
    "max_ee_deviation_during_disturbance_m": max_ee_deviation_during_disturbance_m,
    "max_nullspace_deflection_rad": max_nullspace_deflection_rad,
    "realtime_factor": realtime_factor,
    "torque_smoothness_Nm": torque_smoothness_Nm,
    "rms_nu": rms_nu,
    "max_joint_torque_Nm": max_joint_torque_Nm,
    "peak_torque_fraction": peak_torque_fraction,
    "saturation_count": saturation_count,
    "steady_offset_m": steady_offset_m,
    "min_joint_limit_margin_rad": min_joint_limit_margin_rad,
    "max_joint_speed_fraction": max_joint_speed_fraction,
    "limits": limits,
    "disturbances": disturbance_details,
}


def metric_definitions() -> dict[str, str]:
    """Each metric key → its definition (the docstring of the function that computes it)."""
    import inspect

    status = {
        "status": "How the run ended: completed, tripped (the safety monitor stopped it), failed "
                  "(it raised while running) or interrupted (SIGINT or SIGTERM); the other "
                  "metrics cover the log up to that point.",
        "status_reason": "One line on why a run did not complete; empty when it did.",
        "status_time_s": "Simulated time [s] at which the run stopped early; null when it completed.",
        "status_joint": "The joint a trip or failure concerns, by name; null when none.",
        "status_signal": "SIGINT or SIGTERM for an interrupted run; null otherwise.",
    }
    return {**status, **{key: inspect.cleandoc(fn.__doc__ or "")
                         for key, fn in _METRIC_FUNCTIONS.items()}}


def compute_metrics(log: RunLog, metrics_start_s: float = 1.0) -> dict[str, Any]:
    """All metrics of ``log`` (float or None per key, plus the ``disturbances`` list of dicts).

    The first keys say how the run ended (``status`` and its reason: see
    :class:`~nsimp_drake.experiments.run_status.RunStatus`); the metrics of a run that did
    not complete cover the log up to where it stopped.

    ``metrics_start_s`` starts the window of the RMS/peak metrics; it must lie within
    [t[0], t[-1]] (ValueError otherwise). Disturbance metrics use the look windows and
    ignore it. See :func:`metric_definitions` for the definition of every key.
    """
    log.validate()
    if not log.status.completed:
        return _partial_metrics(log, metrics_start_s)
    _metrics_mask(log, metrics_start_s)  # Validates metrics_start_s.
    details = disturbance_details(log)
    return {
        **log.status.as_metrics(),
        "rms_position_error_m": rms_position_error_m(log, metrics_start_s),
        "peak_position_error_m": peak_position_error_m(log, metrics_start_s),
        "rms_orientation_error_rad": rms_orientation_error_rad(log, metrics_start_s),
        "orientation_drift_rad": orientation_drift_rad(log),
        "settling_time_s": settling_time_s(details),
        "max_ee_deviation_during_disturbance_m": max_ee_deviation_during_disturbance_m(details),
        "max_nullspace_deflection_rad": max_nullspace_deflection_rad(details),
        "realtime_factor": realtime_factor(log),
        "torque_smoothness_Nm": torque_smoothness_Nm(log),
        "rms_nu": rms_nu(log, metrics_start_s),
        "max_joint_torque_Nm": max_joint_torque_Nm(log),
        "peak_torque_fraction": peak_torque_fraction(log),
        "saturation_count": saturation_count(log),
        "steady_offset_m": steady_offset_m(log),
        "min_joint_limit_margin_rad": min_joint_limit_margin_rad(log),
        "max_joint_speed_fraction": max_joint_speed_fraction(log),
        "limits": limits(log),
        "disturbances": details,
    }


_WINDOW_METRICS = ("rms_position_error_m", "peak_position_error_m", "rms_orientation_error_rad",
                   "rms_nu")


def _partial_metrics(log: RunLog, metrics_start_s: float) -> dict[str, Any]:
    """The metrics of a run that stopped early: those of its log up to the stop. A metrics
    window it never reached, or a value that is not finite (it diverged), gives None."""
    reached = metrics_start_s <= float(log.t[-1])
    metrics = compute_metrics(log.replace(status=RunStatus()),
                              metrics_start_s if reached else float(log.t[0]))
    metrics.update(dict.fromkeys(() if reached else _WINDOW_METRICS))
    return {**log.status.as_metrics(), **{key: _finite_or_none(value) for key, value
                                           in metrics.items() if not key.startswith("status")}}


def _finite_or_none(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _finite_or_none(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite_or_none(v) for v in value]
    finite = not isinstance(value, (float, np.floating)) or math.isfinite(value)
    return value if finite else None


# --------------------------------------------------------------------------- json
def _to_json_value(value: Any, where: str) -> Any:
    if value is None or isinstance(value, (str, bool, np.bool_)):
        return bool(value) if isinstance(value, np.bool_) else value
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"metric {where} is {value}; refusing to write a non-finite number to JSON")
        return value
    if isinstance(value, dict):
        return {str(k): _to_json_value(v, f"{where}.{k}" if where else str(k)) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_to_json_value(v, f"{where}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, np.ndarray) and value.ndim == 0:
        return _to_json_value(value.item(), where)
    raise TypeError(f"metric {where} has type {type(value).__name__}, which is not JSON-serializable")


def write_metrics_json(metrics: dict[str, Any], path: str | Path) -> Path:
    """Write ``metrics`` as indented JSON (None → null, numpy scalars → Python numbers).

    Raises ValueError, naming the key, if any value is NaN or infinite; nothing is written then.
    """
    text = json.dumps(_to_json_value(metrics, ""), indent=2, allow_nan=False)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text + "\n", encoding="utf-8")
    return path
