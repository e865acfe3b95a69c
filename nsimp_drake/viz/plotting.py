"""PNG plots of one run, drawn on ``matplotlib.figure.Figure`` objects (no pyplot, no GUI).

:func:`plot_run` writes, into ``out_dir``:

- ``position_error.png``: ‖p_d − p_e‖ [mm] on a log axis, disturbance windows shaded and
  named, each disturbance's settling band dashed over its look window, and the settling
  instant dotted (see :mod:`nsimp_drake.experiments.metrics`);
- ``orientation_error.png``: the rotation-error angle [mrad]; for a position-only task
  (m = 3), which tracks no orientation, the angle the hand has turned from its start
  instead (its drift), so that a hand that turns never shows as a zero error;
- ``joint_torques.png``: the commanded torques τ_i [N m];
- ``nullspace.png``: ν [rad/s] and its integral from the first sample [rad], stacked;
- ``overview.png``: the four panels together (2 × 2).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from nsimp_drake.experiments.disturbance_metrics import (
    disturbance_details,
    nullspace_displacement,
)
from nsimp_drake.experiments.run_log import RunLog

__all__ = ["plot_run", "PLOT_FILE_NAMES"]

PLOT_FILE_NAMES = (
    "position_error.png",
    "orientation_error.png",
    "joint_torques.png",
    "nullspace.png",
    "overview.png",
)

_DPI = 120
_DISTURBANCE_COLOR = "tab:red"
_BAND_COLOR = "tab:green"


def _new_figure(width_in: float, height_in: float) -> Figure:
    return Figure(figsize=(width_in, height_in), dpi=_DPI, layout="constrained")


def _log_floor(values: np.ndarray) -> float:
    """Lower display limit for a log axis: the smallest positive value, but ≥ 1e-4 × max."""
    positive = values[values > 0.0]
    if positive.size == 0:
        return 1e-6
    return float(max(positive.min(), 1e-4 * positive.max()))


def _shade_disturbances(ax: Axes, log: RunLog, *, label_y: float = 0.97) -> None:
    """Shade each disturbance window, mark its start, and write its name (top at ``label_y``, axes units)."""
    for i, d in enumerate(sorted(log.disturbances, key=lambda d: d.start_s)):
        ax.axvspan(
            d.start_s,
            d.end_s,
            color=_DISTURBANCE_COLOR,
            alpha=0.18,
            lw=0,
            label="disturbance" if i == 0 else None,
        )
        ax.axvline(d.start_s, color=_DISTURBANCE_COLOR, lw=0.8, alpha=0.7)
        ax.text(
            d.start_s,
            label_y,
            f" {d.name}",
            transform=ax.get_xaxis_transform(),
            ha="left",
            va="top",
            fontsize="small",
            color=_DISTURBANCE_COLOR,
            clip_on=True,
        )


def _time_span(log: RunLog) -> tuple[float, float]:
    t0, t1 = float(log.t[0]), float(log.t[-1])
    return t0, (t1 if t1 > t0 else t0 + 1e-3)


def _finish(
    ax: Axes, log: RunLog, title: str, xlabel: str, ylabel: str, *, legend_kwargs: dict | None = None
) -> None:
    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, which="major", alpha=0.4)
    ax.grid(True, which="minor", alpha=0.12)
    ax.set_xlim(*_time_span(log))
    ax.legend(**(legend_kwargs or {"loc": "upper right", "fontsize": "small"}))


def _draw_position_error(ax: Axes, log: RunLog) -> None:
    error_mm = 1e3 * log.position_error_norm()
    floor = _log_floor(error_mm)
    ax.semilogy(log.t, np.maximum(error_mm, floor), color="tab:blue", lw=1.2, label="‖p_d − p_e‖")
    _shade_disturbances(ax, log)
    for i, d in enumerate(disturbance_details(log)):
        band_mm = 1e3 * d["band_m"]
        ax.hlines(
            band_mm,
            d["start_s"],
            d["look_window_end_s"],
            colors=_BAND_COLOR,
            linestyles="--",
            lw=1.3,
            label="settling band" if i == 0 else None,
        )
        settled = d["settling_time_s"]
        status = f"settled in {settled:.3f} s" if settled is not None else "not settled"
        ax.annotate(
            f"band {band_mm:.3g} mm, {status}",
            xy=(d["start_s"], band_mm),
            xytext=(4, 3),
            textcoords="offset points",
            ha="left",
            va="bottom",
            fontsize="x-small",
            color="darkgreen",
            bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.75},
            annotation_clip=True,
        )
        if settled is not None:
            ax.axvline(
                d["start_s"] + settled,
                color=_BAND_COLOR,
                ls=":",
                lw=1.3,
                label="settled" if i == 0 else None,
            )
    ax.set_ylim(bottom=0.8 * floor)
    _finish(ax, log, f"{log.scenario_name}: end-effector position error", "time [s]", "position error [mm]")


def _draw_orientation_error(ax: Axes, log: RunLog) -> None:
    error = log.orientation_error_angle()
    if error is None:
        _draw_orientation_drift(ax, log)
        return
    angle_mrad = 1e3 * error
    if np.any(angle_mrad > 0.0):
        floor = _log_floor(angle_mrad)
        ax.semilogy(log.t, np.maximum(angle_mrad, floor), color="tab:purple", lw=1.2, label="rotation-error angle θ")
        ax.set_ylim(bottom=0.8 * floor)
    else:
        ax.plot(log.t, angle_mrad, color="tab:purple", lw=1.2, label="rotation-error angle θ")
        ax.text(0.5, 0.65, "zero orientation error", transform=ax.transAxes, ha="center", va="center", color="0.35")
    _shade_disturbances(ax, log)
    _finish(ax, log, f"{log.scenario_name}: end-effector orientation error", "time [s]", "orientation error [mrad]")


def _draw_orientation_drift(ax: Axes, log: RunLog) -> None:
    """A position-only task: no orientation error exists; show how far the hand turns."""
    drift = log.orientation_drift_angle()
    if drift is None:
        ax.plot(log.t, np.full(log.N, np.nan), color="tab:purple", label="angle turned from the start")
        note = "position-only task (m = 3): orientation not tracked, and not in this log"
    else:
        ax.plot(log.t, 1e3 * drift, color="tab:purple", lw=1.2, label="angle turned from the start")
        note = f"position-only task (m = 3): orientation not tracked; max drift {1e3 * drift.max():.3g} mrad"
    ax.text(0.5, 0.97, note, transform=ax.transAxes, ha="center", va="top", color="0.35",
            bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "none", "alpha": 0.8})
    _shade_disturbances(ax, log)
    _finish(ax, log, f"{log.scenario_name}: end-effector orientation drift (not tracked)", "time [s]",
            "orientation drift [mrad]")


def _draw_torques(ax: Axes, log: RunLog, *, large_legend: bool) -> None:
    for i in range(log.n):
        ax.plot(log.t, log.tau[:, i], lw=1.0, label=f"τ_{i + 1}")
    _shade_disturbances(ax, log, label_y=0.97 if large_legend else 0.9)
    if large_legend:
        legend_kwargs = {"loc": "center left", "bbox_to_anchor": (1.01, 0.5), "fontsize": "small"}
    else:
        # One row above the data: make head room so the legend hides nothing.
        low, high = ax.get_ylim()
        ax.set_ylim(low, high + 0.3 * (high - low))
        legend_kwargs = {"loc": "upper center", "fontsize": "x-small", "ncol": log.n + 1, "columnspacing": 1.0}
    _finish(
        ax, log, f"{log.scenario_name}: commanded joint torques", "time [s]", "torque [N m]", legend_kwargs=legend_kwargs
    )


def _draw_nu(ax: Axes, log: RunLog) -> None:
    for i in range(log.r):
        ax.plot(log.t, log.nu[:, i], lw=1.1, label=f"ν_{i + 1}")
    if log.r > 1:
        ax.plot(log.t, np.linalg.norm(log.nu, axis=1), color="k", ls="--", lw=1.0, label="‖ν‖")
    _shade_disturbances(ax, log)
    _finish(ax, log, f"{log.scenario_name}: null-space velocity ν", "time [s]", "ν [rad/s]")


def _draw_nu_integral(ax: Axes, log: RunLog) -> None:
    displacement = nullspace_displacement(log.t, log.nu)
    for i in range(log.r):
        ax.plot(log.t, displacement[:, i], lw=1.1, label=f"∫ν_{i + 1} dt")
    if log.r > 1:
        ax.plot(log.t, np.linalg.norm(displacement, axis=1), color="k", ls="--", lw=1.0, label="‖∫ν dt‖")
    _shade_disturbances(ax, log)
    _finish(
        ax,
        log,
        f"{log.scenario_name}: null-space displacement ∫ν dt (from t = {log.t[0]:g} s)",
        "time [s]",
        "∫ν dt [rad]",
    )


def _save(fig: Figure, path: Path) -> Path:
    fig.savefig(path, dpi=_DPI)
    return path


def plot_run(log: RunLog, out_dir: Path) -> list[Path]:
    """Write the five PNGs of ``log`` into ``out_dir`` (created if needed); return their paths.

    The files are :data:`PLOT_FILE_NAMES`, in that order.
    """
    log.validate()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []

    fig = _new_figure(10.0, 4.8)
    _draw_position_error(fig.add_subplot(), log)
    paths.append(_save(fig, out_dir / "position_error.png"))

    fig = _new_figure(10.0, 4.8)
    _draw_orientation_error(fig.add_subplot(), log)
    paths.append(_save(fig, out_dir / "orientation_error.png"))

    fig = _new_figure(10.0, 4.8)
    _draw_torques(fig.add_subplot(), log, large_legend=True)
    paths.append(_save(fig, out_dir / "joint_torques.png"))

    fig = _new_figure(10.0, 7.0)
    ax_nu, ax_int = fig.subplots(2, 1, sharex=True)
    _draw_nu(ax_nu, log)
    _draw_nu_integral(ax_int, log)
    ax_nu.set_xlabel("")
    paths.append(_save(fig, out_dir / "nullspace.png"))

    fig = _new_figure(15.0, 9.0)
    axes = fig.subplots(2, 2)
    _draw_position_error(axes[0, 0], log)
    _draw_orientation_error(axes[0, 1], log)
    _draw_torques(axes[1, 0], log, large_legend=False)
    _draw_nu_integral(axes[1, 1], log)
    fig.suptitle(f"{log.scenario_name}: overview", fontsize="x-large")
    paths.append(_save(fig, out_dir / "overview.png"))
    return paths
