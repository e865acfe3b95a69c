"""Plots of a sweep: histograms for random campaigns, heat maps for two-parameter grids.

- Random campaign (`!RandomCollisions`): `histograms.png`, one panel each for the hand
  deviation, the settling time and the torque use, stacked by base (e.g. holding still
  against tracking), with the unstable runs counted in the title; and
  `deviation_vs_force.png`, the hand deviation against the force's magnitude, by link.
- Grid of two axes: `heatmap_<base>.png`, the hand deviation and the null-space
  deflection side by side, every cell labelled with its value. A grid of one axis: the
  same two metrics as lines.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.colors import LogNorm
from matplotlib.figure import Figure

from nsimp_drake.experiments.sweep_config import Grid, SweepConfig
from nsimp_drake.experiments.sweep_results import SUMMARY_METRICS, is_unstable

__all__ = ["plot_sweep"]

DPI = 120
GRID_METRICS = {
    "max_ee_deviation_during_disturbance_m": ("hand deviation", 1e6, "µm"),
    "max_nullspace_deflection_rad": ("null-space deflection ‖∫ν dt‖", 1.0, "rad"),
}


def plot_sweep(config: SweepConfig, rows: list[dict[str, Any]], out_dir: str | Path) -> list[Path]:
    """Writes the sweep's plots into `out_dir`; returns their paths."""
    out_dir = Path(out_dir)
    if not rows:
        return []
    if isinstance(config.runs, Grid):
        return [_grid(config, rows, label, out_dir) for label in dict.fromkeys(r["base"] for r in rows)]
    return [_histograms(config, rows, out_dir), _deviation_vs_force(config, rows, out_dir)]


def _values(rows, key, scale):
    return np.array([scale * row[key] for row in rows if row.get(key) is not None], float)


def _histograms(config: SweepConfig, rows: list[dict], out_dir: Path) -> Path:
    figure = Figure(figsize=(14, 4.2), dpi=DPI, layout="constrained")
    axes = figure.subplots(1, len(SUMMARY_METRICS))
    labels = list(dict.fromkeys(row["base"] for row in rows))
    for ax, (key, (name, scale, unit)) in zip(axes, SUMMARY_METRICS.items()):
        groups = [_values([r for r in rows if r["base"] == label], key, scale) for label in labels]
        everything = np.concatenate(groups) if groups else np.zeros(0)
        if everything.size == 0:
            ax.set_title(f"{name}: no values")
            continue
        positive = everything[everything > 0]
        if key.endswith("_m") and positive.size and positive.max() > 20 * positive.min():
            bins = np.geomspace(positive.min(), positive.max(), 40)
            ax.set_xscale("log")
            groups = [g[g > 0] for g in groups]
        else:
            bins = np.linspace(everything.min(), everything.max() + 1e-12, 40)
        ax.hist(groups, bins=bins, stacked=True, label=labels)
        ax.set(xlabel=f"{name} [{unit}]", ylabel="runs")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    unstable = sum(is_unstable(row) for row in rows)
    figure.suptitle(f"{config.name}: {len(rows)} random collisions, {unstable} unstable")
    path = out_dir / "histograms.png"
    figure.savefig(path)
    return path


def _deviation_vs_force(config: SweepConfig, rows: list[dict], out_dir: Path) -> Path:
    figure = Figure(figsize=(9, 5), dpi=DPI, layout="constrained")
    ax = figure.subplots()
    for body in sorted({row.get("body") for row in rows if row.get("body")}):
        chosen = [r for r in rows if r.get("body") == body
                  and r.get("max_ee_deviation_during_disturbance_m") is not None]
        ax.scatter([r["force_N"] for r in chosen],
                   [1e3 * r["max_ee_deviation_during_disturbance_m"] for r in chosen],
                   s=10, label=body)
    ax.set_yscale("log")
    ax.set(xlabel="collision force [N]", ylabel="hand deviation [mm]",
           title=f"{config.name}: hand deviation against the force, by link hit")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    path = out_dir / "deviation_vs_force.png"
    figure.savefig(path)
    return path


def _grid(config: SweepConfig, rows: list[dict], label: str, out_dir: Path) -> Path:
    axes_config = config.runs.axes
    rows = [row for row in rows if row["base"] == label]
    figure = Figure(figsize=(6.5 * len(GRID_METRICS), 5.2), dpi=DPI, layout="constrained")
    panels = figure.subplots(1, len(GRID_METRICS))
    for ax, (key, (name, scale, unit)) in zip(panels, GRID_METRICS.items()):
        if len(axes_config) == 2:
            _heat_map(ax, figure, rows, axes_config, key, scale)
        else:
            levels = axes_config[0].levels()
            values = [next((scale * r[key] for r in rows if r.get(axes_config[0].field) == level
                            and r.get(key) is not None), np.nan) for level in levels]
            ax.plot(range(len(levels)), values, "o-")
            ax.set_xticks(range(len(levels)), [str(level) for level in levels])
            ax.set(xlabel=axes_config[0].field)
            ax.grid(True, alpha=0.3)
        ax.set_title(f"{name} [{unit}]")
    figure.suptitle(f"{config.name} ({label})")
    path = out_dir / f"heatmap_{label}.png"
    figure.savefig(path)
    return path


def _heat_map(ax, figure: Figure, rows, axes_config, key: str, scale: float) -> None:
    slow, fast = axes_config
    rows_levels, columns_levels = slow.levels(), fast.levels()
    grid = np.full((len(rows_levels), len(columns_levels)), np.nan)
    for row in rows:
        if row.get(key) is None:
            continue
        i, j = rows_levels.index(row[slow.field]), columns_levels.index(row[fast.field])
        grid[i, j] = scale * row[key]
    finite = grid[np.isfinite(grid) & (grid > 0)]
    norm = LogNorm(finite.min(), finite.max()) if finite.size and finite.max() > finite.min() else None
    image = ax.imshow(grid, origin="lower", cmap="viridis", norm=norm, aspect="auto")
    figure.colorbar(image, ax=ax)
    for i in range(grid.shape[0]):
        for j in range(grid.shape[1]):
            if np.isfinite(grid[i, j]):
                shade = image.cmap(image.norm(grid[i, j]))
                dark = 0.299 * shade[0] + 0.587 * shade[1] + 0.114 * shade[2] < 0.5
                ax.text(j, i, f"{grid[i, j]:.3g}", ha="center", va="center", fontsize=8,
                        color="white" if dark else "black")
    ax.set_xticks(range(len(columns_levels)), [f"{v:g}" if isinstance(v, float) else str(v)
                                                for v in columns_levels])
    ax.set_yticks(range(len(rows_levels)), [f"{v:g}" if isinstance(v, float) else str(v)
                                             for v in rows_levels])
    ax.set(xlabel=fast.field.rsplit(".", 1)[-1], ylabel=slow.field.rsplit(".", 1)[-1])
