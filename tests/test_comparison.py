"""The comparison runs end to end (shortened), and its table's numbers come from the logs."""

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from pydrake.common.yaml import yaml_load

from nsimp_drake.experiments.comparison import load_comparison, run_comparison
from nsimp_drake.experiments.metrics import compute_metrics
from nsimp_drake.experiments.run_log import RunLog
from nsimp_drake.viz.comparison_plots import fit_decay_envelope, plot_comparison

DIAGRAMS = Path(__file__).resolve().parents[1] / "diagrams"
COMPARISONS = [p for p in sorted(DIAGRAMS.glob("*.yaml")) if "variants" in yaml_load(filename=str(p))]


@pytest.fixture(scope="module")
def short_comparison(tmp_path_factory):
    out = tmp_path_factory.mktemp("comparison")
    path = DIAGRAMS / "seed_comparison.yaml"
    results = run_comparison(path, out, duration_s=1.5, progress=lambda line: None)
    return path, out, results


def test_every_comparison_file_loads():
    assert COMPARISONS
    for path in COMPARISONS:
        config = load_comparison(path)
        assert {c.name for c in config.conditions} >= {"nominal", "realistic"}


def test_every_variant_and_condition_ran(short_comparison):
    path, out, results = short_comparison
    config = load_comparison(path)
    for condition in config.conditions:
        for variant in config.variants:
            for kind in ("tracking", "collision", "push"):
                assert (out / condition.name / variant.name / kind / "log.npz").is_file()
                assert np.isfinite(results[condition.name][variant.name][kind]["rms_position_error_m"])
    for name in ("comparison.md", "comparison.csv", "comparison.json"):
        assert (out / name).stat().st_size > 500


def test_table_numbers_come_from_the_logs(short_comparison):
    """Recompute a table entry from the saved .npz and find it in the CSV and JSON."""
    path, out, _ = short_comparison
    log = RunLog.load_npz(out / "realistic" / "pid" / "tracking" / "log.npz")
    config = load_comparison(path)
    scenario_metrics_start = min(1.0, 0.5 * 1.5)
    recomputed = compute_metrics(log, scenario_metrics_start)["rms_position_error_m"]
    error = np.linalg.norm(log.p_WE_desired - log.p_WE, axis=1)[log.t >= scenario_metrics_start]
    assert recomputed == pytest.approx(np.sqrt(np.mean(error**2)), rel=1e-12)
    with open(out / "comparison.csv") as stream:
        rows = [r for r in csv.DictReader(stream) if r["condition"] == "realistic"
                and r["variant"] == "pid" and r["task"] == "tracking"
                and r["metric"] == "rms_position_error_m"]
    assert float(rows[0]["value"]) == pytest.approx(recomputed, rel=1e-12)
    stored = json.loads((out / "comparison.json").read_text())
    assert stored["results"]["realistic"]["pid"]["tracking"]["rms_position_error_m"] == pytest.approx(
        recomputed, rel=1e-12)
    assert "joint PID" in (out / "comparison.md").read_text()
    assert len(config.variants) >= 7


def test_comparison_plots_are_written(short_comparison):
    path, out, results = short_comparison
    for figure in plot_comparison(path, results, out):
        assert figure.stat().st_size > 20_000


def test_envelope_fit_recovers_a_known_decay():
    t = np.arange(0.0, 2.0, 1e-3)
    error = 3.0 * np.exp(-4.0 * t) * np.abs(np.cos(60.0 * t)) + 0.2
    A, sigma, b = fit_decay_envelope(t, error)
    assert sigma == pytest.approx(4.0, rel=0.1)
    assert b == pytest.approx(0.2, abs=0.05)
    assert A == pytest.approx(3.0, rel=0.15)


def test_bad_comparison_files_are_refused(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("name: x\nvariants: []\nconditions: [{name: nominal}]\n")
    with pytest.raises(ValueError, match=r"variants must be a list of at least one controller, got \[\]"):
        load_comparison(path)
    path.write_text("name: x\nvariantz: []\n")
    with pytest.raises(ValueError, match=r"bad\.yaml:2:1: variantz must be one of the fields .*, "
                       r"got 'variantz' \(unknown field\)"):
        load_comparison(path)


def test_the_panda_comparison_puts_every_run_on_the_panda(tmp_path):
    """`arm:` in the comparison file: every task (also collision.yaml and nullspace_push.yaml,
    which leave the posture and the elbow to the arm) runs on the Panda, with its PID gains."""
    from nsimp_drake.arms import panda

    path = DIAGRAMS / "panda_comparison.yaml"
    results = run_comparison(path, tmp_path, duration_s=0.4, progress=lambda line: None)
    config = load_comparison(path)
    for condition in config.conditions:
        for variant in config.variants:
            for kind in ("tracking", "collision", "push"):
                log = RunLog.load_npz(tmp_path / condition.name / variant.name / kind / "log.npz")
                np.testing.assert_array_equal(log.effort_limits, [87, 87, 87, 87, 12, 12, 12])
                np.testing.assert_allclose(log.q[0], panda.DEFAULT_Q0, atol=1e-3)
                assert results[condition.name][variant.name][kind]["peak_position_error_m"] < 0.01
    from nsimp_drake.experiments.comparison import make_run_scenario

    pid = make_run_scenario(config, DIAGRAMS, config.conditions[1], config.variants[0], "collision")
    resolved = pid.resolved()
    assert resolved.controller.kp == list(panda.TUNED_PID_KP)
    assert resolved.disturbances[0].body == panda.ELBOW_BODY
    assert resolved.plant_effects.friction.coulomb == list(panda.FRICTION_COULOMB)
