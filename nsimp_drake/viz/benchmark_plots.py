"""The plot of `nsimp-drake bench`: every kind of tick, and the law's tick against n."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from nsimp_drake.experiments.benchmark_ticks import TICK_KINDS

DPI = 120


def plot_benchmark(result: dict, out_dir: str | Path) -> Path:
    """Writes `benchmark.png` into `out_dir`: tick percentiles per kind, and scaling with n."""
    figure = Figure(figsize=(12, 4.8), dpi=DPI, layout="constrained")
    ticks, scaling = figure.subplots(1, 2, width_ratios=(3, 2))
    rows = np.arange(len(TICK_KINDS))
    figures = [result[f"{kind}_tick_us"] for kind in TICK_KINDS]
    ticks.barh(rows, [f["median"] for f in figures], color="tab:blue", alpha=0.7, label="median")
    ticks.scatter([f["p90"] for f in figures], rows, marker="|", s=200, color="tab:orange",
                  label="p90", zorder=3)
    ticks.scatter([f["p99"] for f in figures], rows, marker="|", s=200, color="tab:red",
                  label="p99", zorder=3)
    ticks.set_yticks(rows, [kind.replace("_", " ") for kind in TICK_KINDS])
    ticks.invert_yaxis()
    ticks.set_xscale("log")
    ticks.set(xlabel=f"tick [µs], {result['clock']} clock",
              title=f"one control tick on {result['states']} recorded states "
                    f"(n = {result['n']}, m = {result['m']})")
    ticks.grid(True, which="both", axis="x", alpha=0.3)
    ticks.legend(fontsize=8, loc="lower right")

    n = np.array([row["n"] for row in result["scaling"]], float)
    median = np.array([row["median_us"] for row in result["scaling"]])
    b = result["scaling_exponent"]
    fit = np.exp(np.mean(np.log(median) - b * np.log(n))) * n**b
    scaling.loglog(n, median, "o", color="tab:blue", label="law, median")
    scaling.loglog(n, fit, "--", color="tab:gray", label=f"fit ∝ n^{b:.2f}")
    scaling.set_xticks(n, [str(int(k)) for k in n])
    scaling.set(xlabel="joints n (synthetic serial chain, m = 6)", ylabel="tick [µs]",
                title="the law's tick against n")
    scaling.grid(True, which="both", alpha=0.3)
    scaling.legend(fontsize=8)
    path = Path(out_dir) / "benchmark.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path)
    return path
