"""The limits the controller enforces on itself (`control.limits`), each on its own.

Unit checks of each function, then each limit inside the law at a state where it acts (and
does nothing where it does not), then closed loop: `diagrams/torque_step.yaml` (the rate
limit) and `diagrams/joint_limits.yaml` (the avoidance), and what metrics.json reports.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from arm_model import DYNAMICS
from pydrake.math import RigidTransform

from nsimp_drake.arms.config import default_arm
from nsimp_drake.control.gains import NullSpaceImpedanceGains
from nsimp_drake.control.law import NullSpaceImpedanceLaw, TaskReference
from nsimp_drake.control.limits import (
    LIMIT_NAMES,
    ControllerLimitsConfig,
    joint_limit_torque,
    rate_limited,
    saturated,
    velocity_damping_torque,
)
from nsimp_drake.control.nullspace import NullSpaceBasis
from nsimp_drake.controllers.configs import JointPidConfig
from nsimp_drake.experiments.metrics import compute_metrics
from nsimp_drake.experiments.scenario import load_scenario
from nsimp_drake.experiments.simulation import simulate

ARM_LIMITS = default_arm().limits
N = 7
Q0 = np.array([0.0, 0.6, 0.0, -1.4, 0.0, 1.1, 0.0])
SATURATION, RATE, AVOIDANCE, VELOCITY = range(4)


def laws(config: ControllerLimitsConfig | None = None, estimator="momentum"):
    """(the law with these limits (the defaults if None), the same law without any)."""
    config = ControllerLimitsConfig() if config is None else config
    basis = NullSpaceBasis.anchored_at(DYNAMICS.jacobian(Q0)[:6])
    resolved = config.resolve(ARM_LIMITS, 1e-3)
    return tuple(NullSpaceImpedanceLaw(DYNAMICS, NullSpaceImpedanceGains(), 6, estimator, basis,
                                       limits=limits) for limits in (resolved, None))


def holding(q: np.ndarray, offset=(0.0, 0.0, 0.0)) -> TaskReference:
    X_WE = DYNAMICS.pose(q)
    return TaskReference(RigidTransform(X_WE.rotation(), X_WE.translation() + np.asarray(offset)),
                         np.zeros(6), np.zeros(6), q.copy())


def test_the_limits_come_from_the_arm_model():
    """The iiwa's limits (models/README.md), read from the controller's model plant."""
    np.testing.assert_allclose(np.degrees(ARM_LIMITS.position_upper),
                               [170, 120, 170, 120, 170, 120, 175], atol=1e-9)
    np.testing.assert_allclose(ARM_LIMITS.position_lower, -ARM_LIMITS.position_upper)
    np.testing.assert_allclose(np.degrees(ARM_LIMITS.velocity), [85, 85, 100, 75, 130, 135, 135],
                               atol=1e-9)
    np.testing.assert_allclose(ARM_LIMITS.effort, [320, 320, 176, 176, 110, 40, 40])
    resolved = ControllerLimitsConfig().resolve(ARM_LIMITS, 1e-3)
    np.testing.assert_allclose(resolved.torque_step, 0.1 * ARM_LIMITS.effort)  # 100 × τ_max / s
    np.testing.assert_allclose(resolved.velocity_damping, ARM_LIMITS.effort / ARM_LIMITS.velocity)
    off = ControllerLimitsConfig(torque_saturation=False, torque_rate_limit=False,
                                 joint_limit_avoidance=False, velocity_limiting=False)
    resolved = off.resolve(ARM_LIMITS, 1e-3)
    assert (resolved.effort, resolved.torque_step, resolved.margin, resolved.velocity_onset) == (
        None, None, None, None)


# --------------------------------------------------------------------------- the functions


def test_saturation_and_rate_limit_functions():
    effort = np.array([10.0, 5.0])
    np.testing.assert_array_equal(saturated(np.array([12.0, -7.0]), effort), [10.0, -5.0])
    tau = np.array([3.0, -4.0])
    np.testing.assert_array_equal(saturated(tau, effort), tau)
    previous, step = np.array([0.0, 0.0]), np.array([1.0, 2.0])
    np.testing.assert_array_equal(rate_limited(np.array([5.0, -5.0]), previous, step), [1.0, -2.0])
    tau = np.array([0.1 + 0.2, -1.3])  # within the step: returned to the bit
    assert np.array_equal(rate_limited(tau, np.array([0.25, -0.7]), step), tau)


def test_joint_limit_torque_acts_only_within_the_margin_and_pushes_back():
    lower, upper = ARM_LIMITS.position_lower, ARM_LIMITS.position_upper
    inside = 0.5 * (lower + upper)
    np.testing.assert_array_equal(joint_limit_torque(inside, lower, upper, 0.2, 400.0), 0.0)
    near = inside.copy()
    near[0], near[3] = upper[0] - 0.05, lower[3] + 0.15
    torque = joint_limit_torque(near, lower, upper, 0.2, 400.0)
    np.testing.assert_allclose(torque, [-400 * 0.15, 0, 0, 400 * 0.05, 0, 0, 0])


def test_velocity_damping_is_zero_below_the_onset_and_grows_to_its_maximum():
    limit, damping = ARM_LIMITS.velocity, ARM_LIMITS.effort / ARM_LIMITS.velocity
    for fraction, expected in ((0.5, 0.0), (0.95, 0.0), (0.975, 0.25), (1.0, 1.0), (1.2, 1.0)):
        v = fraction * limit * np.array([1, -1, 1, -1, 1, -1, 1])
        torque = velocity_damping_torque(v, limit, 0.95, damping)
        np.testing.assert_allclose(torque, -expected * damping * v, atol=1e-12)
        assert v @ torque <= 0.0  # it only removes energy
    # C¹ at the onset: the damping grows quadratically from 0.
    v = 0.951 * limit
    assert np.all(np.abs(velocity_damping_torque(v, limit, 0.95, damping)) < 1e-3 * damping * v)


# -------------------------------------------------------------------- inside the law


def test_saturation_clips_the_command_and_feeds_the_observer_what_the_arm_gets():
    """A 20 cm error asks for more than the effort limits: the command is clipped to them, the
    clip is reported, and the momentum observer sees the clipped torque (its rate moves by
    −K_I (τ_cmd − τ_law)), so the clip is not taken for a disturbance."""
    limited, plain = laws()
    q, v = Q0, np.zeros(N)
    reference = holding(q, offset=(0.2, 0.0, -0.1))
    s = limited.initial_estimator_state(q, v)
    step, free = limited.evaluate(q, v, reference, s), plain.evaluate(q, v, reference, s)
    assert np.max(np.abs(free.tau) / ARM_LIMITS.effort) > 1.2  # it would exceed them
    np.testing.assert_array_equal(step.tau_unlimited, free.tau)
    assert np.all(np.abs(step.tau) <= ARM_LIMITS.effort)
    np.testing.assert_allclose(step.tau, np.clip(free.tau, -ARM_LIMITS.effort, ARM_LIMITS.effort))
    assert step.limit_activity[SATURATION] == pytest.approx(np.max(np.abs(free.tau - step.tau)))
    np.testing.assert_allclose(step.estimator_rate,
                               free.estimator_rate - 150.0 * (step.tau - free.tau), rtol=1e-12)
    # The measured-τ_ext law integrates a sensor, not the command: nothing to correct.
    limited_measured, measured = laws(estimator="measured")
    tau_ext = np.ones(N)
    np.testing.assert_array_equal(
        limited_measured.evaluate(q, v, reference, np.zeros(N), tau_ext).estimator_rate,
        measured.evaluate(q, v, reference, np.zeros(N), tau_ext).estimator_rate)


def test_rate_limit_moves_each_joint_at_most_its_step_from_the_last_command():
    limited, plain = laws()
    q, v = Q0, np.zeros(N)
    reference = holding(q, offset=(0.01, 0.0, 0.0))
    s = limited.initial_estimator_state(q, v)
    free = plain.evaluate(q, v, reference, s).tau
    step_max = 0.1 * ARM_LIMITS.effort
    previous = free - np.array([50.0, -50.0, 0.0, 5.0, 20.0, -1.0, 0.0])
    step = limited.evaluate(q, v, reference, s, tau_previous=previous)
    assert np.all(np.abs(step.tau - previous) <= step_max * (1 + 1e-12))
    np.testing.assert_allclose(step.tau - previous, np.clip(free - previous, -step_max, step_max))
    assert step.limit_activity[RATE] == pytest.approx(50.0 - 32.0)
    # From the law's own torque nothing changes, to the bit; with no previous command neither.
    for previous in (free, None):
        again = limited.evaluate(q, v, reference, s, tau_previous=previous)
        assert np.array_equal(again.tau, free) and again.limit_activity[RATE] == 0.0


def test_joint_limit_avoidance_acts_through_the_null_space_only():
    """With joint 1 within its margin the command changes by B Z u: the hand's acceleration
    J B⁻¹ Δτ does not change (1e-9 of the change), joint 1 is accelerated away from its
    limit, and the reported amount is the largest entry of Δτ. Outside the margin, nothing."""
    limited, plain = laws(ControllerLimitsConfig(torque_saturation=False, torque_rate_limit=False,
                                                 velocity_limiting=False))
    v = np.zeros(N)
    for q1, acts in ((ARM_LIMITS.position_upper[0] - 0.05, True), (1.0, False)):
        q = Q0.copy()
        q[0] = q1
        reference = holding(q)
        s = limited.initial_estimator_state(q, v)
        step, free = limited.evaluate(q, v, reference, s), plain.evaluate(q, v, reference, s)
        change = step.tau - free.tau
        if not acts:
            assert np.array_equal(step.tau, free.tau) and step.limit_activity[AVOIDANCE] == 0.0
            continue
        B, J = DYNAMICS.mass_matrix(q), DYNAMICS.jacobian(q)
        acceleration = np.linalg.solve(B, change)
        assert np.max(np.abs(change)) > 1.0
        assert np.linalg.norm(J @ acceleration) < 1e-9 * np.linalg.norm(acceleration)
        assert acceleration[0] < 0.0  # away from the upper limit
        assert step.limit_activity[AVOIDANCE] == pytest.approx(np.max(np.abs(change)))


def test_velocity_damping_opposes_joints_near_their_velocity_limit():
    limited, plain = laws(ControllerLimitsConfig(torque_saturation=False, torque_rate_limit=False,
                                                 joint_limit_avoidance=False))
    q = Q0
    reference = holding(q)
    for fraction, acts in ((0.9, False), (0.99, True)):
        v = np.zeros(N)
        v[3] = fraction * ARM_LIMITS.velocity[3]
        s = limited.initial_estimator_state(q, v)
        step, free = limited.evaluate(q, v, reference, s), plain.evaluate(q, v, reference, s)
        change = step.tau - free.tau
        if not acts:
            assert np.array_equal(step.tau, free.tau)
            continue
        expected = -(0.04 / 0.05) ** 2 * (176.0 / ARM_LIMITS.velocity[3]) * v
        np.testing.assert_allclose(change, expected, rtol=1e-12, atol=1e-12)
        assert step.limit_activity[VELOCITY] == pytest.approx(np.max(np.abs(expected)))


# ------------------------------------------------------------------------- closed loop


def test_torque_step_scenario_respects_the_rate_limit_and_does_not_trip(diagrams_dir):
    """The 10 ms, 200 N hit of diagrams/torque_step.yaml with franka's 1 N m per 1 ms step: the
    limit acts (the unlimited law would jump by 13 N m), |Δτ| ≤ 1 N m every step, no trip."""
    scenario = load_scenario(diagrams_dir / "torque_step.yaml", "duration_s: 1.5")
    log, _ = simulate(scenario)
    assert log.status.completed and log.t[-1] == pytest.approx(1.5)
    step = np.abs(np.diff(log.tau, axis=0))
    assert np.max(step) <= 1.0 + 1e-9
    metrics = compute_metrics(log, 0.5)
    assert metrics["limits"]["torque_rate"]["steps"] >= 10
    assert metrics["limits"]["torque_saturation"]["steps"] == 0
    assert metrics["max_ee_deviation_during_disturbance_m"] < 5e-3


@pytest.fixture(scope="module")
def joint_limit_runs():
    """diagrams/joint_limits.yaml through its stay at the far pose (7 s), with and without the
    avoidance."""
    runs = {}
    for avoid in (True, False):
        scenario = load_scenario("diagrams/joint_limits.yaml", "duration_s: 7.0")
        limits = dataclasses.replace(scenario.controller.limits, joint_limit_avoidance=avoid)
        scenario.controller = dataclasses.replace(scenario.controller, limits=limits)
        log, _ = simulate(scenario)
        runs[avoid] = compute_metrics(log, scenario.metrics_start_s)
    return runs


def test_avoidance_keeps_the_joint_away_without_disturbing_the_hand(joint_limit_runs):
    with_it, without = joint_limit_runs[True], joint_limit_runs[False]
    assert without["min_joint_limit_margin_rad"] < 0.05
    assert with_it["min_joint_limit_margin_rad"] >= 0.1
    assert with_it["rms_position_error_m"] < 1.1 * without["rms_position_error_m"]
    assert with_it["limits"]["joint_limit_avoidance"]["steps"] > 1000
    assert without["limits"]["joint_limit_avoidance"]["steps"] == 0


def test_metrics_report_every_limit_and_none_for_a_controller_without_them():
    scenario = load_scenario("diagrams/collision.yaml", "{duration_s: 0.3, metrics_start_s: 0.1, disturbances: []}")
    metrics = compute_metrics(simulate(scenario)[0], 0.1)
    assert list(metrics["limits"]) == list(LIMIT_NAMES)
    for name in LIMIT_NAMES:
        assert set(metrics["limits"][name]) == {"steps", "largest_Nm"}
    scenario.controller = JointPidConfig()
    assert compute_metrics(simulate(scenario)[0], 0.1)["limits"] is None
