"""The safety monitor: each trip reason, the simulation stopping at the trip step, and what a
tripped run writes and exits with.

Each reason is checked on `control.safety.first_trip` and on the `SafetyMonitor` system in a
Simulator (it must stop at the step that trips); then closed loop, a 1e5 N push trips at
the step it starts, the log ends there, and `nsimp-drake run` says so in one line and
exits 3.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from arm_model import DYNAMICS
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator

from nsimp_drake.arms.config import default_arm
from nsimp_drake.cli import main
from nsimp_drake.control.safety import (
    TRIP_KINDS,
    SafetyBounds,
    SafetyMonitorConfig,
    first_trip,
)
from nsimp_drake.control.safety_kernel import clearly_safe
from nsimp_drake.controllers.safety_monitor import SafetyMonitor
from nsimp_drake.experiments.metrics import compute_metrics
from nsimp_drake.experiments.scenario import load_scenario
from nsimp_drake.experiments.simulation import simulate

LIMITS = default_arm().limits
BOUNDS = SafetyMonitorConfig().bounds(LIMITS)
N = 7
Q0 = np.array([0.0, 0.6, 0.0, -1.4, 0.0, 1.1, 0.0])
PUSH = ("{disturbances: [!ForcePulse {name: push, body: iiwa_link_4, p_BoBq_B: [0, 0.1, 0], "
        "force_W: [0, 100000.0, 0], start_s: 0.3, duration_s: 0.1}]}")


def safe_step():
    """(q, q̇, τ, τ_ext, position error) well inside every bound."""
    return Q0.copy(), np.full(N, 0.1), np.full(N, 10.0), np.full(N, 5.0), 1e-3


def breaking(kind: str):
    """A step that breaks exactly the check `kind` (and, for the later checks, none before)."""
    q, v, tau, tau_ext, error = safe_step()
    if kind == "nan":
        v[2] = np.nan
    elif kind == "torque_limit":
        tau[5] = -41.0  # joint 6's limit is 40 N m
    elif kind == "position_limit":
        q[1] = LIMITS.position_lower[1] - 1e-6
    elif kind == "velocity_limit":
        v[3] = 1.01 * LIMITS.velocity[3]
    elif kind == "task_error":
        error = 0.0501
    elif kind == "external_torque":
        tau_ext[0] = 321.0
    return q, v, tau, tau_ext, error


@pytest.mark.parametrize("kind", TRIP_KINDS)
def test_each_reason_trips_and_names_the_joint(kind):
    trip = first_trip(*breaking(kind), BOUNDS)
    assert trip is not None and trip.kind == kind
    expected_joint = {"nan": -1, "torque_limit": 5, "position_limit": 1, "velocity_limit": 3,
                      "task_error": -1, "external_torque": 0}[kind]
    assert trip.joint == expected_joint
    text = trip.describe(default_arm().joint_names())
    if expected_joint >= 0:
        assert text.startswith(f"iiwa_joint_{expected_joint + 1} ")


def test_a_safe_step_does_not_trip_and_the_bounds_are_strict():
    assert first_trip(*safe_step(), BOUNDS) is None
    q, v, tau, _, _ = safe_step()
    at_the_bounds = (LIMITS.position_upper.copy(), LIMITS.velocity.copy(), LIMITS.effort.copy(),
                     BOUNDS.max_external_torque_Nm.copy(), 0.05)
    assert first_trip(*at_the_bounds, BOUNDS) is None  # on a limit is not beyond it
    assert first_trip(q, v, tau, None, 1e-3, BOUNDS) is None  # no τ_ext input: not checked


def test_the_bounds_are_configurable():
    config = SafetyMonitorConfig(max_position_error_m=0.01, max_external_torque_Nm=[3.0])
    bounds = config.bounds(LIMITS)
    assert first_trip(*safe_step(), bounds).kind == "external_torque"  # 5 N m > 3 N m
    q, v, tau, _, _ = safe_step()
    assert first_trip(q, v, tau, None, 0.02, bounds).kind == "task_error"


def run_monitor(step, until_s=0.05):
    """A SafetyMonitor alone in a Simulator, its inputs fixed to `step`; (trip, time, status)."""
    q, v, tau, tau_ext, error = step
    monitor = SafetyMonitor(DYNAMICS, BOUNDS, 1e-3, default_arm().joint_names())
    simulator = Simulator(monitor)
    context = simulator.get_mutable_context()
    X_WE = DYNAMICS.pose(np.nan_to_num(q))
    monitor.GetInputPort("state").FixValue(context, np.concatenate((q, v)))
    monitor.GetInputPort("tau").FixValue(context, tau)
    monitor.GetInputPort("tau_external").FixValue(context, tau_ext)
    monitor.GetInputPort("X_WE_desired").FixValue(
        context, RigidTransform(X_WE.rotation(), X_WE.translation() + [error, 0.0, 0.0]))
    simulator.Initialize()
    status = simulator.AdvanceTo(until_s)
    return monitor.trip(context), context.get_time(), status, monitor.GetOutputPort(
        "tripped").Eval(context)[0]


@pytest.mark.parametrize("kind", TRIP_KINDS)
def test_the_monitor_stops_the_simulation_at_the_step_that_trips(kind):
    latched, time_s, status, tripped = run_monitor(breaking(kind))
    assert latched is not None and latched[0].kind == kind and latched[1] == 0.0
    assert time_s == 0.0 and tripped == 1.0
    assert status.reason().name == "kReachedTerminationCondition"


def test_the_monitor_lets_a_safe_run_finish():
    latched, time_s, status, tripped = run_monitor(safe_step())
    assert latched is None and time_s == pytest.approx(0.05) and tripped == 0.0
    assert status.reason().name == "kReachedBoundaryTime"


def test_a_big_push_trips_at_its_first_step_and_the_log_ends_there():
    scenario = load_scenario("diagrams/collision.yaml", PUSH)
    scenario.duration_s, scenario.metrics_start_s = 1.0, 0.1
    log, handles = simulate(scenario)
    assert log.status.state == "tripped" and log.status.time_s == pytest.approx(0.3)
    assert log.status.joint == "iiwa_joint_1" and "external torque" in log.status.reason
    assert log.t[-1] == pytest.approx(0.3) and log.N == 301
    assert np.max(np.abs(log.tau_ext[-1])) > 1e4 and np.max(np.abs(log.tau_ext[-2])) == 0.0
    metrics = compute_metrics(log, 0.1)
    assert (metrics["status"], metrics["status_joint"]) == ("tripped", "iiwa_joint_1")
    assert handles.monitor is not None


def test_without_the_monitor_nothing_stops_the_run():
    scenario = load_scenario("diagrams/collision.yaml", "{duration_s: 0.2, metrics_start_s: 0.1, disturbances: [], monitor: {enabled: false}}")
    log, handles = simulate(scenario)
    assert handles.monitor is None and log.status.completed


def test_cli_says_a_run_tripped_in_one_line_and_exits_3(tmp_path, capsys, diagrams_dir):
    out = tmp_path / "run"
    code = main(["run", str(diagrams_dir / "collision.yaml"), "--out", str(out), "--duration",
                 "0.5", "--set", PUSH])
    assert code == 3
    lines = [line for line in capsys.readouterr().err.splitlines() if "nsimp-drake:" in line]
    assert len(lines) == 1 and "tripped at t = 0.300 s" in lines[0] and "iiwa_joint_1" in lines[0]
    written = json.loads((out / "metrics.json").read_text())
    assert written["status"] == "tripped" and written["status_time_s"] == pytest.approx(0.3)
    with np.load(out / "log.npz") as data:
        assert data["t"][-1] == pytest.approx(0.3)


def test_the_comparison_table_says_which_runs_tripped(tmp_path, diagrams_dir):
    """A tripped run's cells cover it only up to the trip: the table says so under itself."""
    from nsimp_drake.experiments.comparison import load_comparison
    from nsimp_drake.experiments.comparison_tables import RUN_KINDS, write_tables

    config = load_comparison(diagrams_dir / "seed_comparison.yaml")
    results = {c.name: {v.name: {kind: {"status": "completed"} for kind in RUN_KINDS}
                        for v in config.variants} for c in config.conditions}
    tripped = {"status": "tripped", "status_time_s": 4.5,
               "status_reason": "iiwa_joint_4 beyond its velocity limit"}
    first = config.variants[0]
    results[config.conditions[0].name][first.name]["tracking"] = tripped
    write_tables(config, results, tmp_path)
    text = (tmp_path / "comparison.md").read_text()
    assert text.count("tripped at t = 4.500 s") == 1
    assert f"- {first.label}, tracking: tripped at t = 4.500 s (iiwa_joint_4" in text


def test_the_fast_check_never_passes_a_state_beyond_a_bound():
    """`SafetyBounds.clearly_inside`, the one vector comparison of the common case, passes
    only states inside every exact bound, at and around each bound (1e-13 relative), and
    no NaN; `first_trip` then finds nothing. The monitor's compiled test
    (`safety_kernel.clearly_safe`) answers as it does, with the hand's position error on
    either side of its bound."""
    rng = np.random.default_rng(3)
    table = DYNAMICS.tree
    directions = rng.normal(size=(20000, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    radii = rng.choice([0.01, 0.05 * (1 - 1e-9), 0.05 * (1 + 1e-9), 1.0], size=20000)
    bounds = SafetyBounds(LIMITS, 0.05, LIMITS.effort * 0.5)
    middle = (LIMITS.position_lower + LIMITS.position_upper) / 2
    half = (LIMITS.position_upper - LIMITS.position_lower) / 2
    edges = np.vstack((LIMITS.effort, half, LIMITS.velocity, bounds.max_external_torque_Nm))
    passed = 0
    for k in range(20000):
        scale = rng.choice([0.5, 1.0 - 1e-13, 1.0, 1.0 + 1e-13, 1.5], size=edges.shape,
                           p=[0.92, 0.02, 0.02, 0.02, 0.02])
        tau, offset, v, tau_ext = rng.choice([-1.0, 1.0], size=edges.shape) * scale * edges
        q = middle + offset
        p_WE_desired = DYNAMICS.pose(q).translation() + radii[k] * directions[k]
        for measured in (tau_ext, np.zeros(0)):
            expected = (bounds.clearly_inside(q, v, tau, measured if measured.size else None)
                        and radii[k] < 0.05)
            assert clearly_safe(table, *bounds.box, np.concatenate((q, v)), tau, measured,
                                p_WE_desired, 0.05) == expected
        if bounds.clearly_inside(q, v, tau, tau_ext):
            passed += 1
            assert np.all(np.abs(tau) <= LIMITS.effort) and np.all(np.abs(v) <= LIMITS.velocity)
            assert np.all((q >= LIMITS.position_lower) & (q <= LIMITS.position_upper))
            assert np.all(np.abs(tau_ext) <= bounds.max_external_torque_Nm)
            assert first_trip(q, v, tau, tau_ext, 0.0, bounds) is None
        assert bounds.clearly_inside(q, v, tau, None) >= bounds.clearly_inside(q, v, tau, tau_ext)
    assert 1000 < passed < 20000
    nan = np.full(7, np.nan)
    assert not bounds.clearly_inside(nan, np.zeros(7), np.zeros(7), None)
    assert not clearly_safe(table, *bounds.box, np.concatenate((nan, np.zeros(7))), np.zeros(7),
                            np.zeros(0), np.zeros(3), 0.05)
    assert first_trip(nan, np.zeros(7), np.zeros(7), None, 0.0, bounds).kind == "nan"
