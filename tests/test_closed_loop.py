"""System tests of the closed loop: the physics each theorem of the seed promises.

Each test simulates the iiwa under the controller and checks an outcome with a
tolerance that a wrong controller (a flipped sign, the seed's literal estimator,
a missing term) misses by orders of magnitude.
"""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from nsimp_drake.experiments.diagram import make_plant_dynamics
from nsimp_drake.experiments.scenario import Scenario
from nsimp_drake.experiments.simulation import simulate
from nsimp_drake.plant.disturbances import JointTorque, NullSpaceTorque
from nsimp_drake.tasks.reachability import solve_pose_ik
from nsimp_drake.tasks.trajectories import HoldPoseConfig

POSITION_OFFSET = [0.03, -0.02, 0.025]
RPY_OFFSET = [0.15, -0.1, 0.2]
CONSTANT_TAU_EXT = [2.0, -6.0, 1.5, 4.0, -1.0, 1.5, 0.5]


def hold_scenario(name, duration_s, estimator="momentum", disturbances=(), offset=True,
                  **changes) -> Scenario:
    """The iiwa holding a pose (offset from its start, or not), with a plant equal to the model."""
    hold = HoldPoseConfig(POSITION_OFFSET, RPY_OFFSET) if offset else HoldPoseConfig()
    scenario = Scenario(name=name, duration_s=duration_s, metrics_start_s=0.0, trajectory=hold,
                        disturbances=list(disturbances), **changes)
    scenario.controller.estimator = estimator
    return scenario


def reachable_posture(scenario: Scenario) -> np.ndarray:
    """A q_d that puts E exactly at the held pose, so (e_t, e_q) = 0 is an equilibrium."""
    dynamics = make_plant_dynamics(scenario)
    X_WE0 = dynamics.pose(scenario.initial_posture())
    X_WEd = RigidTransform(RotationMatrix(RollPitchYaw(RPY_OFFSET)) @ X_WE0.rotation(),
                           X_WE0.translation() + POSITION_OFFSET)
    q_d = solve_pose_ik(dynamics.plant, dynamics.frame_E, X_WEd, scenario.initial_posture(),
                        position_tolerance_m=1e-9, angle_tolerance_rad=1e-8)
    assert q_d is not None
    return q_d


def final(array: np.ndarray, seconds: float, log) -> np.ndarray:
    """The samples of `array` in the last `seconds` of the log."""
    return array[log.t >= log.t[-1] - seconds]


def slow_root(stiffness: float, damping: float) -> float:
    """The slower decay rate [1/s] of ë + D ė + K e = 0 (overdamped)."""
    return 0.5 * (damping - np.sqrt(damping**2 - 4.0 * stiffness))


def test_errors_converge_to_zero_without_disturbance():
    scenario = hold_scenario("stability", 5.0)
    q_d = reachable_posture(scenario)
    scenario.q_desired = list(q_d)
    log, _ = simulate(scenario)

    position_error = log.position_error_norm()
    angle_error = log.orientation_error_angle()
    assert position_error[0] > 0.03 and angle_error[0] > 0.25
    assert np.max(final(position_error, 1.0, log)) < 1e-6
    # The article's D_o = 300, K_o = 500 make the orientation loop overdamped: its
    # error must decay at exactly the slow root (1.675/s) of s² + D_o s + K_o.
    t3, t5 = np.searchsorted(log.t, [3.0, 5.0])
    rate = np.log(angle_error[t3] / angle_error[t5]) / (log.t[t5] - log.t[t3])
    assert rate == pytest.approx(slow_root(500.0, 300.0), rel=0.02)
    assert angle_error[-1] < 1e-3 * angle_error[0]
    assert np.max(np.abs(final(log.nu, 0.5, log))) < 1e-3
    # The null space heads for the preferred posture, which is compatible with the pose.
    assert np.max(np.abs(log.q[-1] - q_d)) < 5e-3
    assert np.max(np.abs(log.gamma[-1])) < 1e-2


@pytest.fixture(scope="module")
def steady_load_runs():
    """The same constant unmodelled joint load, with each estimator."""
    runs = {}
    for estimator in ("momentum", "measured", "off", "literal"):
        scenario = hold_scenario(f"steady_{estimator}", 4.0, estimator,
                                 [JointTorque("load", CONSTANT_TAU_EXT, start_s=0.5)], offset=False)
        runs[estimator] = simulate(scenario)[0]
    return runs


@pytest.mark.parametrize("estimator", ["momentum", "measured"])
def test_constant_load_is_estimated_and_rejected(steady_load_runs, estimator):
    log = steady_load_runs[estimator]
    tau_ext = np.asarray(CONSTANT_TAU_EXT)
    assert np.max(final(log.position_error_norm(), 0.5, log)) < 1e-7
    # The orientation's transient decays at the overdamped loop's slow 1.7/s.
    assert np.max(final(log.orientation_error_angle(), 0.5, log)) < 2e-5
    np.testing.assert_allclose(log.gamma[-1], -tau_ext, atol=1e-3 * np.linalg.norm(tau_ext))


def test_without_estimator_a_constant_load_leaves_a_steady_offset(steady_load_runs):
    offset = np.linalg.norm(steady_load_runs["off"].e_t[-1, :3])
    corrected = np.linalg.norm(steady_load_runs["momentum"].e_t[-1, :3])
    assert offset > 1e-3  # millimetres, against the micrometres of the corrected estimator
    assert offset > 1e3 * corrected


def test_seed_literal_estimator_settles_at_the_wrong_value(steady_load_runs):
    """DESIGN §2.6: the seed's γ̇ = −K_I γ + τ_ext + … settles at γ = K_I⁻¹ τ_ext, not −τ_ext."""
    log = steady_load_runs["literal"]
    tau_ext = np.asarray(CONSTANT_TAU_EXT)
    K_I = 150.0
    e_gamma = log.gamma[-1] + tau_ext
    assert np.linalg.norm(e_gamma) > 0.9 * np.linalg.norm(tau_ext)
    assert np.linalg.norm(log.e_t[-1, :3]) > 1e-3
    # Its steady γ is within the task's reach of K_I⁻¹ τ_ext (small, of the wrong sign).
    assert np.linalg.norm(log.gamma[-1]) < 2.0 * np.linalg.norm(tau_ext) / K_I + 1e-6


def test_momentum_observer_realizes_the_corrected_law(steady_load_runs):
    """The sensorless observer gives the γ of the corrected law fed the true τ_ext.

    The sensor reports each step's τ_ext one sample late, so `measured` lags by a step.
    """
    momentum, measured = steady_load_runs["momentum"], steady_load_runs["measured"]
    scale = np.linalg.norm(CONSTANT_TAU_EXT)
    assert np.max(np.abs(momentum.gamma[:-1] - measured.gamma[1:])) < 1e-3 * scale


def lyapunov_v1(log, K_p=500.0, K_o=500.0, K_gamma=150.0) -> np.ndarray:
    """V₁ = ½|e_v|² + ½ K_p |p_ε|² + 4 K_o (1 − η) + ½ K_γ |γ + τ_ext|² along the log."""
    eta = np.sqrt(np.clip(1.0 - np.sum((0.5 * log.e_t[:, 3:6]) ** 2, axis=1), 0.0, 1.0))
    e_gamma = log.gamma + log.tau_ext
    return (0.5 * np.sum(log.e_v**2, axis=1) + 0.5 * K_p * np.sum(log.e_t[:, :3] ** 2, axis=1)
            + 4.0 * K_o * (1.0 - eta) + 0.5 * K_gamma * np.sum(e_gamma**2, axis=1))


@pytest.mark.parametrize("estimator", ["measured", "literal"])
def test_lyapunov_v1_never_increases(estimator):
    """V̇₁ = −e_vᵀ D_v e_v − e_γᵀ K_γ K_I e_γ ≤ 0 holds for the corrected law only."""
    scenario = hold_scenario(f"lyapunov_{estimator}", 0.6, estimator,
                             [JointTorque("load", CONSTANT_TAU_EXT, start_s=0.0)])
    scenario.plant.time_step_s = scenario.controller.period_s = 1e-4
    log, _ = simulate(scenario)
    V1 = lyapunov_v1(log)
    increase = np.max(np.diff(V1))
    if estimator == "measured":
        assert increase <= 1e-6 * V1[0]
        assert V1[-1] < 0.05 * V1[0]
    else:  # e_γ settles at (1 + K_I⁻¹) τ_ext: V₁ stalls far from zero.
        assert V1[-1] > 0.5 * V1[0]


def test_nullspace_push_moves_the_elbow_not_the_hand():
    push = NullSpaceTorque("push", [12.0], start_s=0.5, duration_s=2.0, ramp_s=0.3)
    scenario = Scenario(name="push", duration_s=3.0, metrics_start_s=0.0,
                        trajectory=HoldPoseConfig(), disturbances=[push])
    log, _ = simulate(scenario)
    elbow_motion = np.max(np.abs(log.q - log.q[0]))
    hand_deviation = np.max(log.position_error_norm())
    assert elbow_motion > 0.05
    assert hand_deviation < 5e-5
