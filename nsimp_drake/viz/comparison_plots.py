"""Plots of a controller comparison: errors of all variants on one axes, the collision, torques."""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from nsimp_drake.experiments.comparison import load_comparison
from nsimp_drake.experiments.disturbance_metrics import nullspace_displacement
from nsimp_drake.experiments.run_log import RunLog

DPI = 120
ZOOM_BEFORE_S = 0.2
ZOOM_AFTER_S = 2.0


def fit_decay_envelope(t: np.ndarray, error: np.ndarray, window_s: float = 0.1
                       ) -> tuple[float, float, float]:
    """Fits the article's envelope `A e^{−σ t} + b` to the upper envelope of `error` (t from 0).

    The envelope is the running max over the next `window_s` seconds, which removes the
    oscillation of an underdamped response. σ (the article's ζ ω_n) [1/s] is searched on a
    log grid; A and b [same unit as error] solve a linear least-squares problem for each σ.
    Returns (A, σ, b).
    """
    step = max(1, int(round(window_s / max(np.median(np.diff(t)), 1e-9))))
    padded = np.concatenate((error, np.full(step, error[-1])))
    envelope = np.array([padded[k:k + step].max() for k in range(error.size)])
    best = (np.inf, 0.0, 0.0, 0.0)
    for sigma in np.geomspace(0.1, 500.0, 400):
        basis = np.column_stack((np.exp(-sigma * t), np.ones_like(t)))
        (A, b), *_ = np.linalg.lstsq(basis, envelope, rcond=None)
        residual = float(np.sum((basis @ [A, b] - envelope) ** 2))
        if residual < best[0]:
            best = (residual, float(A), float(sigma), float(b))
    return best[1], best[2], best[3]


def _figure(rows: int = 1, height: float = 4.5) -> Figure:
    return Figure(figsize=(11, height * rows), dpi=DPI, layout="constrained")


def _shade_disturbances(ax, log: RunLog) -> None:
    for window in log.disturbances:
        ax.axvspan(window.start_s, max(window.end_s, window.start_s + 0.01), color="tab:red",
                   alpha=0.15, label=f"{window.name}")


def plot_comparison(config_path: str | Path, results: dict, out_dir: str | Path) -> list[Path]:
    """Writes, per condition, the comparison plots into `out_dir`; returns their paths.

    Runs without a log are left out, and runs that did not complete are labelled so. Where
    the platform forks (Linux), each condition is drawn in a process of its own, side by
    side (about 3 s a condition); `results` is not read (the logs are).
    """
    names = [condition.name for condition in load_comparison(config_path).conditions]
    jobs = [(config_path, out_dir, name) for name in names]
    if len(jobs) < 2 or "fork" not in multiprocessing.get_all_start_methods():
        return [path for job in jobs for path in _plot_condition(job)]
    with ProcessPoolExecutor(min(len(jobs), os.cpu_count() or 1),
                             mp_context=multiprocessing.get_context("fork")) as pool:
        return [path for paths in pool.map(_plot_condition, jobs) for path in paths]


def _plot_condition(job: tuple) -> list[Path]:
    """The plots of one condition: job = (comparison file, out_dir, condition name)."""
    config_path, out_dir, name = job
    config = load_comparison(config_path)
    out_dir = Path(out_dir)
    tracking, collision = (_logs(config, out_dir / name, task)
                           for task in ("tracking", "collision"))
    if not tracking or not collision:
        return []
    title = f"{config.name}, {name} plant"
    return [
        _errors(tracking, title, out_dir / f"position_error_{name}.png"),
        _collision_zoom(collision, title, out_dir / f"collision_zoom_{name}.png"),
        _envelopes(collision, title, out_dir / f"error_envelope_{name}.png"),
        _torques(tracking, title, out_dir / f"joint_torques_{name}.png"),
        _nullspace(tracking, title, out_dir / f"nullspace_{name}.png"),
    ]


def _logs(config, condition_dir: Path, task: str) -> dict[str, RunLog]:
    """The logs of one task by variant label; a run that did not complete says how it ended."""
    logs = {}
    for variant in config.variants:
        path = condition_dir / variant.name / task / "log.npz"
        if path.is_file():
            log = RunLog.load_npz(path)
            state = log.status.state
            logs[variant.label if log.status.completed else f"{variant.label} ({state})"] = log
    return logs


def _errors(logs: dict[str, RunLog], title: str, path: Path) -> Path:
    figure = _figure()
    ax = figure.subplots()
    for label, log in logs.items():
        ax.semilogy(log.t, 1e3 * np.maximum(log.position_error_norm(), 1e-7), lw=0.9, label=label)
    _shade_disturbances(ax, next(iter(logs.values())))
    ax.set(xlabel="time [s]", ylabel="position error ‖p_d − p_e‖ [mm]",
           title=f"{title}: end-effector position error, all controllers")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="lower right", ncol=2)
    figure.savefig(path)
    return path


def _collision_window(log: RunLog) -> tuple[float, float]:
    """The zoom window around the first disturbance, or the whole log if none acted."""
    inside = [d for d in log.disturbances if d.start_s < log.t[-1]]
    if not inside:
        return log.t[0], log.t[-1]
    start = inside[0].start_s
    return start - ZOOM_BEFORE_S, min(start + ZOOM_AFTER_S, log.t[-1])


def _collision_zoom(logs: dict[str, RunLog], title: str, path: Path) -> Path:
    figure = _figure()
    ax = figure.subplots()
    first = next(iter(logs.values()))
    lo, hi = _collision_window(first)
    for label, log in logs.items():
        keep = (log.t >= lo) & (log.t <= hi)
        ax.plot(log.t[keep], 1e3 * log.position_error_norm()[keep], lw=1.0, label=label)
    _shade_disturbances(ax, first)
    ax.set_xlim(lo, hi)
    ax.set_yscale("log")
    ax.set(xlabel="time [s]", ylabel="position error [mm]",
           title=f"{title}: response to a collision on link 4, hand holding still")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="upper right", ncol=2)
    figure.savefig(path)
    return path


def _envelopes(logs: dict[str, RunLog], title: str, path: Path) -> Path:
    figure = _figure()
    ax = figure.subplots()
    for (label, log), color in zip(logs.items(), _colors(len(logs))):
        lo, hi = _collision_window(log)
        error = 1e3 * log.position_error_norm()
        keep = (log.t >= lo + ZOOM_BEFORE_S) & (log.t <= hi)
        t, e = log.t[keep], error[keep]
        if t.size < 10:
            continue
        peak = int(np.argmax(e))
        tau = t[peak:] - t[peak]
        if tau.size < 10:
            continue
        A, sigma, b = fit_decay_envelope(tau, e[peak:])
        ax.plot(t, e, color=color, lw=0.6, alpha=0.5)
        ax.plot(t[peak:], A * np.exp(-sigma * tau) + b, color=color, lw=2.0,
                label=f"{label}: A = {A:.2g} mm, ζω = {sigma:.3g}/s, b = {b:.2g} mm")
    ax.set_yscale("log")
    ax.set(xlabel="time [s]", ylabel="position error [mm]",
           title=f"{title}: error envelope after the collision, fitted A e^(−ζωt) + b")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")
    figure.savefig(path)
    return path


def _colors(count: int) -> list:
    import matplotlib

    return [matplotlib.colormaps["tab10"](k % 10) for k in range(count)]


def _torques(logs: dict[str, RunLog], title: str, path: Path) -> Path:
    figure = _figure(rows=len(logs), height=1.9)
    axes = np.atleast_1d(figure.subplots(len(logs), 1, sharex=True))
    for ax, (label, log) in zip(axes, logs.items()):
        for j in range(log.n):
            ax.plot(log.t, log.tau[:, j], lw=0.6, label=f"τ_{j + 1}")
        ax.set_ylabel("τ [N m]")
        ax.set_title(label, fontsize=9)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7, ncol=7, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    figure.suptitle(f"{title}: commanded joint torques")
    figure.savefig(path)
    return path


def _nullspace(logs: dict[str, RunLog], title: str, path: Path) -> Path:
    figure = _figure()
    ax = figure.subplots()
    for label, log in logs.items():
        ax.plot(log.t, np.linalg.norm(nullspace_displacement(log.t, log.nu), axis=1), lw=1.0,
                label=label)
    _shade_disturbances(ax, next(iter(logs.values())))
    ax.set(xlabel="time [s]", ylabel="null-space coordinate |∫ν dt| [rad]",
           title=f"{title}: null-space coordinate (self-motion from the start)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", ncol=2)
    figure.savefig(path)
    return path
