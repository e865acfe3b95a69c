"""Per-disturbance metrics of one run: the settling band, the settling time, the hand's
deviation and the null-space deflection, each over the disturbance's *look window*.

The look window of a disturbance (disturbances sorted by start time) holds the samples
from its start up to (not including) the start of the next disturbance that starts
strictly later, or up to the end of the log for the last one.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from nsimp_drake.experiments.run_log import DisturbanceWindow, RunLog

__all__ = [
    "SETTLING_BAND_FACTOR",
    "SETTLING_BAND_FLOOR_M",
    "SETTLING_BASELINE_PERCENTILE",
    "SETTLING_BASELINE_WINDOW_S",
    "SETTLING_MIN_BASELINE_SAMPLES",
    "disturbance_details",
    "look_window_mask",
    "nullspace_displacement",
    "settling_band_m",
    "settling_time_in_window_s",
]

SETTLING_BAND_FLOOR_M = 0.5e-3  # The settling band is never narrower than 0.5 mm.
SETTLING_BAND_FACTOR = 2.0  # Band = factor × baseline percentile (or the floor).
SETTLING_BASELINE_WINDOW_S = 1.0  # Baseline: the last second before the disturbance.
SETTLING_BASELINE_PERCENTILE = 95.0
SETTLING_MIN_BASELINE_SAMPLES = 5  # Fewer baseline samples than this: band = floor.
# The null-space deflection of a disturbance is read until this long after it ends [s],
# so that the drift of the posture during a long tracking task does not count as one.
DEFLECTION_AFTER_END_S = 1.0



def _sorted_disturbances(log: RunLog) -> list[DisturbanceWindow]:
    return sorted(log.disturbances, key=lambda d: (d.start_s, d.end_s, d.name))


def look_window_mask(log: RunLog, disturbance: DisturbanceWindow) -> tuple[np.ndarray, float]:
    """Samples of the look window of ``disturbance`` and the window's end time [s].

    The window is ``start_s ≤ t < next_start`` where ``next_start`` is the earliest start
    among the log's disturbances that start strictly later (disturbances that start at the
    same time share a window); for the last disturbance it is ``start_s ≤ t ≤ t[-1]``.
    """
    later = [d.start_s for d in log.disturbances if d.start_s > disturbance.start_s]
    if later:
        next_start = min(later)
        return (log.t >= disturbance.start_s) & (log.t < next_start), next_start
    return log.t >= disturbance.start_s, float(log.t[-1])


def settling_band_m(log: RunLog, disturbance: DisturbanceWindow) -> tuple[float, int]:
    """Settling band [m] of a disturbance and the number of baseline samples it used.

    band = max(0.5 mm, 2 × P95), where P95 is the 95th percentile (numpy's linear
    interpolation) of ‖e_p‖ over the baseline: the samples with
    ``start_s − 1 s ≤ t < start_s``. If less than one second of history precedes the
    disturbance the baseline is whatever there is; if it holds fewer than 5 samples the
    band is the 0.5 mm floor alone. The baseline is taken as is, even if an earlier
    disturbance's transient falls into it.
    """
    t = log.t
    baseline = (t >= disturbance.start_s - SETTLING_BASELINE_WINDOW_S) & (t < disturbance.start_s)
    count = int(np.count_nonzero(baseline))
    if count < SETTLING_MIN_BASELINE_SAMPLES:
        return SETTLING_BAND_FLOOR_M, count
    p95 = float(np.percentile(log.position_error_norm()[baseline], SETTLING_BASELINE_PERCENTILE))
    return max(SETTLING_BAND_FLOOR_M, SETTLING_BAND_FACTOR * p95), count


def settling_time_in_window_s(t: np.ndarray, error: np.ndarray, start_s: float, band: float) -> float | None:
    """Time from ``start_s`` until ``error`` last re-enters ``[0, band]`` within the samples given.

    ``t``, ``error``: the look-window samples. Returns 0.0 if the error never exceeds the
    band, None if the last sample is still outside it (not settled). Otherwise, with ``k``
    the last sample outside the band, the crossing time is interpolated linearly between
    samples ``k`` and ``k + 1``.
    """
    if t.size == 0:
        return None
    outside = error > band
    if not np.any(outside):
        return 0.0
    if outside[-1]:
        return None
    k = int(np.flatnonzero(outside)[-1])
    fraction = (error[k] - band) / (error[k] - error[k + 1])
    t_cross = t[k] + fraction * (t[k + 1] - t[k])
    return float(max(0.0, t_cross - start_s))


def nullspace_displacement(t: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """(len(t), r) cumulative trapezoid ∫_{t[0]}^{t} ν dt [rad], zero at the first sample."""
    out = np.zeros_like(nu, dtype=np.float64)
    if t.size > 1:
        dt = np.diff(t)[:, None]
        out[1:] = np.cumsum(0.5 * (nu[1:] + nu[:-1]) * dt, axis=0)
    return out


def disturbance_details(log: RunLog) -> list[dict[str, Any]]:
    """Per-disturbance metrics, sorted by start time. Keys of each dict:

    - ``name``, ``start_s``, ``end_s``: the disturbance window.
    - ``look_window_end_s``: end of its look window [s] (next start, or the log's last time).
    - ``band_m``: settling band (:func:`settling_band_m`); ``baseline_samples``: samples it used.
    - ``settling_time_s``: time from ``start_s`` until ‖e_p‖ last leaves the band in the look
      window, i.e. after which it stays inside (:func:`settling_time_in_window_s`); 0.0 if it
      never leaves; None if it is still outside at the end of the look window.
    - ``max_ee_deviation_m``: max ‖e_p‖ over the look window (None if the window is empty).
    - ``max_nullspace_deflection_rad``: max of ‖∫_{start}^{t} ν dt‖ (trapezoid, from the
      window's first sample) over the look window cut at ``end_s + DEFLECTION_AFTER_END_S``
      (None if the window is empty).
    """
    error = log.position_error_norm()
    details = []
    for d in _sorted_disturbances(log):
        mask, window_end = look_window_mask(log, d)
        band, count = settling_band_m(log, d)
        t_w = log.t[mask]
        if t_w.size:
            settling = settling_time_in_window_s(t_w, error[mask], d.start_s, band)
            max_dev = float(np.max(error[mask]))
            near = t_w <= d.end_s + DEFLECTION_AFTER_END_S
            displacement = nullspace_displacement(t_w[near], log.nu[mask][near])
            deflection = float(np.max(np.linalg.norm(displacement, axis=1)))
        else:
            settling = max_dev = deflection = None
        details.append(
            {
                "name": d.name,
                "start_s": d.start_s,
                "end_s": d.end_s,
                "look_window_end_s": window_end,
                "band_m": band,
                "baseline_samples": count,
                "settling_time_s": settling,
                "max_ee_deviation_m": max_dev,
                "max_nullspace_deflection_rad": deflection,
            }
        )
    return details
