"""Sweeps on the engine: the same rows serially, on a LocalCluster and on a separately
started scheduler and worker; a sweep killed half-way finishes with every row once; the
random draws are reproducible and physical."""

from __future__ import annotations

import json
import os
import re
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from nsimp_drake.cli import main
from nsimp_drake.experiments.collision_draws import (
    _inside,
    link_surfaces,
    sample_surface_point,
)
from nsimp_drake.experiments.scenario import load_scenario
from nsimp_drake.experiments.sweep import plan_runs, run_sweep, set_field
from nsimp_drake.experiments.sweep_config import load_sweep
from nsimp_drake.experiments.sweep_results import is_unstable, summarize, worst_runs
from nsimp_drake.validation import FieldError

REPO = Path(__file__).resolve().parents[1]
DIAGRAMS = REPO / "diagrams"
TIMING_KEYS = {"run_wall_time_s", "realtime_factor"}


def _campaign(tmp_path: Path, count: int = 6, seed: int = 3) -> Path:
    path = tmp_path / "campaign.yaml"
    path.write_text(f"""
name: test_campaign
bases:
  - {{scenario: {DIAGRAMS / 'collision.yaml'}, duration_s: 1.6, label: hold}}
  - {{scenario: {DIAGRAMS / 'seed_benchmark.yaml'}, duration_s: 1.6, label: track}}
runs: !RandomCollisions {{count: {count}, seed: {seed}, start_s: [0.8, 1.0], force_N: [60.0, 120.0]}}
batch_size: 2
""")
    return path


def _rows(out: Path) -> dict[str, dict]:
    rows = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    ids = [row["run_id"] for row in rows]
    assert len(ids) == len(set(ids)), f"a run appears twice: {ids}"
    return {row["run_id"]: {k: v for k, v in row.items() if k not in TIMING_KEYS} for row in rows}


@pytest.fixture(scope="module")
def serial_rows(tmp_path_factory) -> dict[str, dict]:
    tmp = tmp_path_factory.mktemp("serial")
    run_sweep(_campaign(tmp), tmp / "out", workers=0)
    return _rows(tmp / "out")


def test_serial_campaign_rows_are_physical(serial_rows):
    assert len(serial_rows) == 6
    for row in serial_rows.values():
        assert row["status"] == "completed"
        # A 60–120 N hit of up to 0.2 s moves the hand, by far less than the 5 cm a safety
        # monitor would call a lost task, and the observer brings it back.
        assert 1e-6 < row["max_ee_deviation_during_disturbance_m"] < 0.02
        assert row["settling_time_s"] is not None and row["settling_time_s"] < 0.6
        assert 0.0 < row["peak_torque_fraction"] < 1.0
        assert 60.0 - 1e-9 <= row["force_N"] <= 120.0 + 1e-9
    assert {row["base"] for row in serial_rows.values()} == {"hold", "track"}


def test_local_cluster_gives_the_same_rows_as_serial(tmp_path, serial_rows):
    out = tmp_path / "out"
    run_sweep(_campaign(tmp_path), out, workers=2)
    assert _rows(out) == serial_rows
    assert (out / "results.parquet").stat().st_size > 0


def test_killed_sweep_restarts_and_ends_with_every_row_once(tmp_path, serial_rows):
    path, out = _campaign(tmp_path), tmp_path / "out"
    process = subprocess.Popen([sys.executable, "-m", "nsimp_drake.cli.main", "sweep", str(path),
                                "--out", str(out), "--workers", "0"],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    results = out / "results.jsonl"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and process.poll() is None:
        if results.exists() and results.read_text().count("\n") >= 2:
            break
        time.sleep(0.05)
    process.send_signal(signal.SIGKILL)
    process.wait(timeout=30)
    done_before = results.read_text().count("\n")
    assert 2 <= done_before < 6
    with open(results, "a") as stream:  # a line the kill cut off half-way
        stream.write('{"run_id": "test_campaign-0000')
    assert main(["sweep", str(path), "--out", str(out), "--workers", "0"]) == 0
    assert _rows(out) == serial_rows


def test_rerun_into_a_finished_sweep_runs_nothing_and_another_sweep_is_refused(tmp_path,
                                                                            serial_rows):
    path, out = _campaign(tmp_path), tmp_path / "out"
    run_sweep(path, out, workers=0, limit=2)
    assert len(_rows(out)) == 2
    _, _, store = run_sweep(path, out, workers=0)
    assert len(store.rows()) == 6 and _rows(out) == serial_rows
    other = tmp_path / "other"
    other.mkdir()
    with pytest.raises(ValueError, match="holds the results of another sweep"):
        run_sweep(_campaign(other, seed=99), out, workers=0)


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def test_sweep_through_a_separately_started_scheduler_and_worker(tmp_path, serial_rows):
    bin_dir = Path(sys.executable).parent
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    scheduler = subprocess.Popen([str(bin_dir / "dask"), "scheduler", "--host", "127.0.0.1",
                                  "--port", str(port), "--no-dashboard"],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    worker = subprocess.Popen([str(bin_dir / "dask"), "worker", address, "--nthreads", "1",
                               "--nworkers", "1", "--no-dashboard", "--host", "127.0.0.1"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    try:
        out = tmp_path / "out"
        assert main(["sweep", str(_campaign(tmp_path)), "--out", str(out),
                     "--scheduler", address]) == 0
        assert _rows(out) == serial_rows
    finally:
        for process in (worker, scheduler):
            process.terminate()
        for process in (worker, scheduler):
            process.wait(timeout=30)


# ---------------------------------------------------------------- the plan and the draws
def test_each_draw_depends_on_its_seed_alone(tmp_path):
    few = plan_runs(load_sweep(_campaign(tmp_path, count=2, seed=10)), tmp_path / "x.yaml")
    many = plan_runs(load_sweep(_campaign(tmp_path, count=6, seed=10)), tmp_path / "x.yaml")
    again = plan_runs(load_sweep(_campaign(tmp_path, count=6, seed=10)), tmp_path / "x.yaml")
    assert [run.scenario_yaml() for run in few] == [run.scenario_yaml() for run in many[:2]]
    assert [run.scenario_yaml() for run in many] == [run.scenario_yaml() for run in again]
    assert len({run.scenario_yaml() for run in many}) == 6
    assert [run.seed for run in many] == list(range(10, 16))


def test_surface_points_lie_on_the_link_surface_and_pushes_point_inward(tmp_path):
    scenario = load_scenario(DIAGRAMS / "collision.yaml")
    surfaces = link_surfaces(scenario)
    rng = np.random.default_rng(0)
    for surface in surfaces:
        for _ in range(20):
            p_B, n_B = sample_surface_point(surface, rng)
            assert np.linalg.norm(n_B) == pytest.approx(1.0)
            # On the surface: just outside along the normal is outside every primitive,
            # just inside is inside one of them.
            assert not any(_inside(p.shape, p.X_BG, p_B + 1e-4 * n_B) for p in surface.primitives)
            assert any(_inside(p.shape, p.X_BG, p_B - 1e-4 * n_B) for p in surface.primitives)
    runs = plan_runs(load_sweep(_campaign(tmp_path, count=6)), tmp_path / "x.yaml")
    for run in runs:
        pulse = run.scenario.disturbances[0]
        surface = next(s for s in surfaces if s.body == pulse.body)
        force_B = surface.X_WB0.rotation().inverse() @ np.asarray(pulse.force_W)
        # The force points into the link: against the outward normal, within the 30° cone.
        p_B = np.asarray(pulse.p_BoBq_B)
        inward = any(_inside(p.shape, p.X_BG, p_B + 1e-4 * force_B / np.linalg.norm(force_B))
                     for p in surface.primitives)
        assert inward, f"{run.run_id}: the force points out of {pulse.body}"


@pytest.mark.parametrize("name", ["collision_campaign", "nullspace_gain_grid"])
def test_every_sweep_file_plans_valid_runs(name):
    path = DIAGRAMS / f"{name}.yaml"
    config = load_sweep(path)
    runs = plan_runs(config, path)
    expected = config.runs.count if name == "collision_campaign" else 6 * 5
    assert len(runs) == expected and len({run.run_id for run in runs}) == expected
    if name == "collision_campaign":  # half holding still, half tracking, in the realistic plant
        assert sum(run.params["base"] == "hold" for run in runs) == expected // 2
        assert all(run.scenario.plant_effects.enabled_effects() for run in runs)


def test_grid_sets_each_combination(tmp_path):
    path = tmp_path / "grid.yaml"
    path.write_text(f"""
name: grid
bases: [{{scenario: {DIAGRAMS / 'nullspace_push.yaml'}, duration_s: 2.0, label: push}}]
runs: !Grid
  axes:
    - {{field: controller.gains.K_q, values: [10.0, 40.0]}}
    - {{field: controller.estimator, words: [momentum, "off"]}}
""")
    runs = plan_runs(load_sweep(path), path)
    assert [(run.scenario.controller.gains.K_q, run.scenario.controller.estimator) for run in runs] \
        == [([10.0], "momentum"), ([10.0], "off"), ([40.0], "momentum"), ([40.0], "off")]


@pytest.mark.parametrize("text, field", [
    ("bases: []", "bases"),
    ("bases: [{scenario: a.yaml, comparison: b.yaml}]", "bases[0]"),
    ("bases: [{scenario: X}]\nruns: !RandomCollisions {count: 0}", "runs.count"),
    ("bases: [{scenario: X}]\nruns: !RandomCollisions {force_N: [100.0, 50.0]}", "runs.force_N"),
    ("bases: [{scenario: X}]\nruns: !RandomCollisions {cone_deg: 95.0}", "runs.cone_deg"),
    ("bases: [{scenario: X}]\nruns: !Grid {axes: []}", "runs.axes"),
    ("bases: [{scenario: X}]\nruns: !Grid {axes: [{field: a, values: [1.0], words: [b]}]}",
     "runs.axes[0]"),
    ("bases: [{scenario: X}]\nbatch_size: 0", "batch_size"),
])
def test_bad_sweep_files_name_the_field(tmp_path, text, field):
    path = tmp_path / "bad.yaml"
    path.write_text(text.replace("X", str(DIAGRAMS / "collision.yaml")))
    # The file, line and column first (where the value was written), then the field.
    with pytest.raises(FieldError, match=r"^\S*bad\.yaml:\d+:\d+: " + re.escape(field) + " must be"):
        load_sweep(path)


def test_unknown_field_and_link_are_refused(tmp_path):
    scenario = load_scenario(DIAGRAMS / "collision.yaml")
    with pytest.raises(FieldError, match="controller.gains.K_qq"):
        set_field(scenario, "controller.gains.K_qq", 1.0)
    with pytest.raises(FieldError, match="runs.bodies"):
        link_surfaces(scenario, ["no_such_link"])


def test_summary_counts_outcomes_and_ranks_the_worst():
    rows = [{"run_id": "a", "status": "completed", "settling_time_s": 0.1,
             "max_ee_deviation_during_disturbance_m": 1e-3, "peak_torque_fraction": 0.2},
            {"run_id": "b", "status": "tripped", "settling_time_s": None,
             "max_ee_deviation_during_disturbance_m": 5e-2, "peak_torque_fraction": 1.0},
            {"run_id": "c", "status": "failed"},
            {"run_id": "d", "status": "completed", "settling_time_s": 0.3,
             "max_ee_deviation_during_disturbance_m": 3e-3, "peak_torque_fraction": 0.4}]
    summary = summarize(rows)
    assert summary["fractions"] == {"completed": 0.5, "tripped": 0.25, "failed": 0.25,
                                    "unstable": 0.5}
    assert summary["statistics"]["settling_time_s"]["max"] == pytest.approx(0.3)
    assert summary["statistics"]["max_ee_deviation_during_disturbance_m"]["median"] == \
        pytest.approx(3e-3)
    assert [row["run_id"] for row in worst_runs(rows, 3)] == ["b", "c", "d"]
    assert is_unstable(rows[2]) and not is_unstable(rows[0])
