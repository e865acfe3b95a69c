"""Tests of the baseline controllers (issue 3): joint PID, joint inverse dynamics and
Cartesian impedance with static null-space projection, plus the joint reference they use.

Each baseline runs in a minimal closed loop built here (a discrete iiwa, a short waypoint
trajectory, a constant posture, the controller) and must track under a bound of its own,
about 2–3× what it measures; a deliberately broken variant of each must violate it.
"""

import dataclasses

import numpy as np
import pytest
from pydrake.common.yaml import yaml_load_typed
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, MatrixGain

from nsimp_drake.arms import iiwa14
from nsimp_drake.arms.dynamics import ArmDynamics
from nsimp_drake.arms.iiwa14 import DEFAULT_Q0
from nsimp_drake.arms.model_file import (
    add_end_effector_frame,
    add_iiwa,
    make_arm_model_plant,
)
from nsimp_drake.arms.payload import PayloadConfig
from nsimp_drake.control.cartesian_impedance import (
    cartesian_impedance_torque,
    static_nullspace_projector,
)
from nsimp_drake.controllers.cartesian_impedance_controller import (
    CartesianImpedanceController,
)
from nsimp_drake.controllers.configs import (
    CartesianImpedanceConfig,
    JointInverseDynamicsConfig,
    JointPidConfig,
    JointReferenceConfig,
)
from nsimp_drake.controllers.joint_inverse_dynamics_controller import (
    make_joint_inverse_dynamics_controller,
)
from nsimp_drake.controllers.joint_pid_controller import (
    make_joint_pid_controller,
    make_joint_pid_diagram,
)
from nsimp_drake.controllers.joint_reference import (
    _compiled_path,
    _stepped_path,
    differential_ik_velocity,
    make_joint_reference,
)
from nsimp_drake.experiments.pid_tuning import (
    pole_placement_gains,
    sampled_loop_spectral_radius,
    tune_joint_pid,
)
from nsimp_drake.experiments.scenario import Scenario
from nsimp_drake.tasks.pose_trajectory_source import PoseTrajectorySource
from nsimp_drake.tasks.trajectories import (
    ConstantPoseTrajectory,
    HoldPoseConfig,
    Waypoint,
    WaypointPoseTrajectory,
    WaypointTrajectoryConfig,
)

N = 7
H = 1e-3  # plant step = control period [s]
P_FE_F = [0.0, 0.0, 0.1]
Q0 = np.asarray(DEFAULT_Q0, float)
METRICS_START_S = 0.5  # the motion starts here; skips the PID's initial gravity sag
# RMS ‖p_d − p_e‖ bounds over t ≥ 0.5 s [m], ~2–3× the measured values (in brackets) on the
# 2-move trajectory below (0.2 m along y with a 0.3 rad roll, 1.2 s per move, ≤ 0.31 m/s):
BOUNDS_M = {
    "pid": 0.15e-3,  # [0.059 mm RMS, 0.135 mm peak]
    "inverse_dynamics": 0.025e-3,  # [0.0083 mm RMS, 0.0127 mm peak]
    "cartesian_impedance": 2.0e-3,  # [0.85 mm RMS, 1.32 mm peak]
}


class _Delayed:
    """A trajectory lagging `delay_s` behind another (for a broken reference)."""

    def __init__(self, trajectory, delay_s):
        self._trajectory, self._delay = trajectory, delay_s

    def sample(self, t):
        return self._trajectory.sample(t - self._delay)


@pytest.fixture(scope="module")
def model():
    plant, frame_E = make_arm_model_plant(P_FE_F)
    return plant, ArmDynamics(plant, frame_E)


@pytest.fixture(scope="module")
def trajectory(model):
    config = WaypointTrajectoryConfig(waypoints=[Waypoint([0.0, 0.2, 0.0], [0.3, 0.0, 0.0])], laps=1)
    return WaypointPoseTrajectory(config, model[1].pose(Q0))


@pytest.fixture(scope="module")
def duration(trajectory):
    return trajectory.end_time() + 0.3


@pytest.fixture(scope="module")
def reference(model, trajectory, duration):
    return make_joint_reference(trajectory, model[1], Q0, Q0, JointReferenceConfig(), duration)


def closed_loop(controller, trajectory, duration_s, model, velocity_gain=None):
    """Simulates `controller` on a discrete iiwa; returns (t, ‖p_d − p_e‖ [m]).

    Ports are connected by name when the controller has them. `velocity_gain` (6×6), if
    given, multiplies V_WE_desired on its way to the controller (to break it on purpose).
    """
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=H, use_sampled_output_ports=False),
                                 builder)
    add_iiwa(plant)
    add_end_effector_frame(plant, P_FE_F)
    plant.Finalize()
    source = builder.AddSystem(PoseTrajectorySource(trajectory))
    posture = builder.AddSystem(ConstantVectorSource(Q0))
    controller = builder.AddSystem(controller)
    builder.Connect(plant.get_state_output_port(), controller.GetInputPort("estimated_state"))
    for name in ("X_WE_desired", "V_WE_desired", "A_WE_desired"):
        if controller.HasInputPort(name):
            output = source.GetOutputPort(name)
            if name == "V_WE_desired" and velocity_gain is not None:
                gain = builder.AddSystem(MatrixGain(velocity_gain))
                builder.Connect(output, gain.get_input_port())
                output = gain.get_output_port()
            builder.Connect(output, controller.GetInputPort(name))
    if controller.HasInputPort("q_desired"):
        builder.Connect(posture.get_output_port(), controller.GetInputPort("q_desired"))
    builder.Connect(controller.GetOutputPort("tau"), plant.get_actuation_input_port())
    state_log = LogVectorOutput(plant.get_state_output_port(), builder, H)
    simulator = Simulator(builder.Build())
    context = simulator.get_mutable_context()
    plant.SetPositions(plant.GetMyMutableContextFromRoot(context), Q0)
    simulator.AdvanceTo(duration_s)
    log = state_log.FindLog(context)
    dynamics = model[1]
    t = log.sample_times()
    error = np.array([np.linalg.norm(trajectory.sample(tk).p_WE - dynamics.pose(x[:N]).translation())
                      for tk, x in zip(t, log.data().T)])
    return t, error


def rms_error(t, error):
    window = t >= METRICS_START_S
    return float(np.sqrt(np.mean(error[window] ** 2)))


# ---------------------------------------------------------------------- joint reference
def test_joint_reference_is_accurate_and_consistent(model, trajectory, reference):
    plant, dynamics = model
    position, angle = reference.task_errors(trajectory, dynamics)
    assert np.max(position) < 1e-5  # measured 4e-10 m
    assert np.max(angle) < 1e-5
    assert np.all(reference.q_knots >= plant.GetPositionLowerLimits())
    assert np.all(reference.q_knots <= plant.GetPositionUpperLimits())
    np.testing.assert_allclose(reference.q_knots[0], Q0)
    # q̇_ref and q̈_ref are the derivatives of q_ref.
    t, dt = 1.2345, 1e-5
    finite_difference = (reference.q.value(t + dt) - reference.q.value(t - dt)) / (2 * dt)
    np.testing.assert_allclose(reference.q_dot.value(t), finite_difference, atol=1e-7)
    acceleration = (reference.q_dot.value(t + dt) - reference.q_dot.value(t - dt)) / (2 * dt)
    np.testing.assert_allclose(reference.q_ddot.value(t), acceleration, atol=1e-5)
    assert np.max(np.abs(reference.q_ddot.value(t))) > 0.01  # the reference really moves
    source = reference.state_and_acceleration_source()
    assert source.get_output_port().size() == 3 * N


@pytest.mark.parametrize("task_dimension", [6, 3])
def test_the_compiled_differential_ik_is_the_numpy_one(model, trajectory, task_dimension):
    """`control.differential_ik_kernel` on the model's table against the numpy formula on
    the plant: the same rate to 1e-11 relative at random states and times (a lost λ², a
    transposed projector or a sign moves it by far more), and the same reference."""
    dynamics, config = model[1], JointReferenceConfig()
    rng = np.random.default_rng(8)
    worst = 0.0
    for _ in range(200):
        q = Q0 + rng.normal(0.0, 0.3, Q0.size)
        t = rng.uniform(0.0, trajectory.end_time())
        args = (dynamics, trajectory, t, q, Q0 + rng.normal(0.0, 0.3, Q0.size), config,
                task_dimension)
        fast, slow = differential_ik_velocity(*args), differential_ik_velocity(*args,
                                                                              compiled=False)
        worst = max(worst, np.abs(fast - slow).max() / np.abs(slow).max())
    assert worst <= 1e-11, worst
    wrong = differential_ik_velocity(dynamics, trajectory, 1.0, Q0 + 0.1, Q0, dataclasses.replace(
        config, posture_gain=2.0 * config.posture_gain), task_dimension)
    assert np.abs(wrong - differential_ik_velocity(dynamics, trajectory, 1.0, Q0 + 0.1, Q0,
                                                   config, task_dimension)).max() > 1e-3


@pytest.mark.parametrize("task_dimension", [6, 3])
def test_the_compiled_reference_is_the_stepped_one(model, trajectory, duration, task_dimension):
    """`make_joint_reference`'s one compiled RK4 call (`differential_ik_path`) gives the knots
    of RK4 stepped in Python, one differential-IK call per stage, to 1e-12 relative (the
    poses are sampled at once, the same to rounding); a stage at the wrong time is caught."""
    dynamics, config = model[1], JointReferenceConfig()
    times = np.linspace(0.0, 1.5, 1501)
    q_d = Q0 + 0.1
    compiled = _compiled_path(trajectory, dynamics, times, Q0, q_d, config, task_dimension)
    stepped = _stepped_path(trajectory, dynamics, times, Q0, q_d, config, task_dimension)
    for fast, slow in zip(compiled, stepped):
        assert np.abs(fast - slow).max() <= 1e-12 * np.abs(slow).max()
    late = _stepped_path(trajectory, dynamics, times + 1e-3, Q0, q_d, config, task_dimension)
    assert np.abs(late[1] - stepped[1]).max() > 1e-6 * np.abs(stepped[1]).max()


def test_joint_reference_posture_term_moves_only_in_the_null_space(model):
    _, dynamics = model
    hold = ConstantPoseTrajectory(HoldPoseConfig(), dynamics.pose(Q0))
    q_d = Q0.copy()
    q_d[2] = 0.8  # a posture the hand pose allows only partly
    reference = make_joint_reference(hold, dynamics, Q0, q_d, JointReferenceConfig(posture_gain=5.0), 3.0)
    assert reference.max_position_error_m(hold, dynamics) < 1e-5
    assert abs(reference.q_knots[-1, 2] - Q0[2]) > 0.2  # the elbow has turned toward q_d


def test_joint_reference_raises_when_it_leaves_the_joint_limits(model):
    _, dynamics = model
    q0 = Q0.copy()
    q0[3] = -2.0  # near joint 4's lower limit −2.094 rad; moving the hand in bends it further
    config = WaypointTrajectoryConfig(waypoints=[Waypoint([-0.15, 0.0, 0.0], [0.0, 0.0, 0.0])], laps=1)
    trajectory = WaypointPoseTrajectory(config, dynamics.pose(q0))
    with pytest.raises(ValueError, match=r"joint 3 \(iiwa_joint_4\) at t = "):
        make_joint_reference(trajectory, dynamics, q0, q0, JointReferenceConfig(), trajectory.end_time())


# The iiwa's own gains, which a scenario fills into configs left empty (Scenario.resolved).
IIWA_CARTESIAN_DAMPING = [340.0, 340.0, 340.0, 24.0, 24.0, 24.0]


def iiwa_pid_config(**changes) -> JointPidConfig:
    """JointPidConfig with the iiwa's tuned gains, then `changes`."""
    return dataclasses.replace(JointPidConfig(kp=list(iiwa14.TUNED_PID_KP), ki=list(iiwa14.TUNED_PID_KI),
                                              kd=list(iiwa14.TUNED_PID_KD)), **changes)


def iiwa_cartesian_config(**changes) -> CartesianImpedanceConfig:
    """CartesianImpedanceConfig with the iiwa's damping, then `changes`."""
    return dataclasses.replace(CartesianImpedanceConfig(D=list(IIWA_CARTESIAN_DAMPING)), **changes)


def test_the_arm_fills_in_the_per_arm_gains():
    """Left empty, the PID gains are the iiwa's tuned ones and the Cartesian damping is
    critical damping on its task-space inertia, which rounds to the documented 340 and 24."""
    pid = Scenario(controller=JointPidConfig()).resolved().controller
    assert (pid.kp, pid.ki, pid.kd) == (list(iiwa14.TUNED_PID_KP), list(iiwa14.TUNED_PID_KI),
                                        list(iiwa14.TUNED_PID_KD))
    assert Scenario(controller=CartesianImpedanceConfig()).resolved().controller.D == IIWA_CARTESIAN_DAMPING
    stiffer = Scenario(controller=CartesianImpedanceConfig(K=[12000.0] * 3 + [1200.0] * 3)).resolved()
    np.testing.assert_allclose(stiffer.controller.D, 2.0 * np.array(IIWA_CARTESIAN_DAMPING), rtol=0.03)
    given = Scenario(controller=JointPidConfig(kp=[1.0])).resolved().controller
    assert given.kp == [1.0] and given.kd == list(iiwa14.TUNED_PID_KD)


# ---------------------------------------------------------------------- closed-loop tracking
def _pid(model, reference):
    return make_joint_pid_controller(iiwa_pid_config(), reference, N)


def _inverse_dynamics(model, reference):
    return make_joint_inverse_dynamics_controller(JointInverseDynamicsConfig(), model[0], reference)


def _cartesian(model, reference):
    return CartesianImpedanceController.from_config(iiwa_cartesian_config(), model[1])


@pytest.mark.parametrize("name, make", [("pid", _pid), ("inverse_dynamics", _inverse_dynamics),
                                        ("cartesian_impedance", _cartesian)])
def test_each_baseline_tracks(model, trajectory, duration, reference, name, make):
    t, error = closed_loop(make(model, reference), trajectory, duration, model)
    assert t[-1] == pytest.approx(duration, abs=1.5 * H)
    assert rms_error(t, error) < BOUNDS_M[name]
    assert error[-1] < BOUNDS_M[name]  # back at the start pose, still there


def _pid_gains():
    return iiwa_pid_config().gains(N)


SWAP_ANGULAR_LINEAR = np.block([[np.zeros((3, 3)), np.eye(3)], [np.eye(3), np.zeros((3, 3))]])


def test_broken_baselines_violate_their_bounds(model, trajectory, duration, reference):
    kp, ki, kd = _pid_gains()
    late = make_joint_reference(_Delayed(trajectory, H), model[1], Q0, Q0, JointReferenceConfig(),
                                duration)
    gains = iiwa_cartesian_config().gains(N)
    broken = [  # (whose bound, controller, gain on V_WE_desired); [measured RMS]
        # No integral: nothing holds gravity (no model), the arm sags [4.0 mm].
        ("pid", make_joint_pid_diagram(kp, np.zeros(N), kd, reference), None),
        # Positive feedback [diverges, ~1 m].
        ("pid", make_joint_pid_diagram(-kp, ki, kd, reference), None),
        # The reference one control period late (e.g. a hold on it) [0.19 mm].
        ("inverse_dynamics",
         make_joint_inverse_dynamics_controller(JointInverseDynamicsConfig(), model[0], late), None),
        # No stiffness: only the damping drags the hand along [2.8 mm].
        ("cartesian_impedance",
         CartesianImpedanceController(model[1], dataclasses.replace(gains, K=np.zeros(6))), None),
        # The classic law, damping ẋ = J q̇ instead of the velocity error [20.6 mm].
        ("cartesian_impedance", CartesianImpedanceController(model[1], gains), np.zeros((6, 6))),
        # V_WE_desired wired linear-first, so the controller reorders it wrongly [38 mm].
        ("cartesian_impedance", CartesianImpedanceController(model[1], gains), SWAP_ANGULAR_LINEAR),
    ]
    for name, controller, velocity_gain in broken:
        t, error = closed_loop(controller, trajectory, duration, model, velocity_gain)
        assert not rms_error(t, error) < BOUNDS_M[name], controller.get_name()


# ---------------------------------------------------------------------- Cartesian impedance law
def _random_postures(plant, count, seed=3):
    rng = np.random.default_rng(seed)
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    return [rng.uniform(0.7 * lower, 0.7 * upper) for _ in range(count)]


def test_cartesian_impedance_torque_at_rest_on_target_is_gravity_plus_projected_posture(model):
    plant, dynamics = model
    gains = iiwa_cartesian_config().gains(N)
    rng = np.random.default_rng(7)
    for q in _random_postures(plant, 5):
        v = np.zeros(N)
        terms = dynamics.terms(q, v)
        X_WEd = RigidTransform(terms.X_WE)
        on_posture = cartesian_impedance_torque(terms, q, v, X_WEd, np.zeros(6), q, gains)
        np.testing.assert_allclose(on_posture.tau, terms.g, atol=1e-9 * np.linalg.norm(terms.g))
        q_d = q + rng.normal(0.0, 0.3, N)
        step = cartesian_impedance_torque(terms, q, v, X_WEd, np.zeros(6), q_d, gains)
        P = np.eye(N) - np.linalg.pinv(terms.J) @ terms.J
        np.testing.assert_allclose(step.tau, terms.g + P @ (gains.k_n * (q_d - q)), atol=1e-9)
        np.testing.assert_allclose(step.e_t, 0.0, atol=1e-12)
        # Moving with the desired velocity: the damping acts on the velocity error only.
        v = rng.normal(0.0, 0.5, N)
        terms = dynamics.terms(q, v)
        moving = cartesian_impedance_torque(terms, q, v, X_WEd, terms.J @ v, q, gains)
        expected = terms.g + terms.Cv - P @ (gains.d_n * v)
        np.testing.assert_allclose(moving.tau, expected, atol=1e-9 * np.linalg.norm(terms.g))


def test_static_projector_annihilates_task_wrenches_but_is_not_dynamically_consistent(model):
    plant, dynamics = model
    rng = np.random.default_rng(11)
    for q in _random_postures(plant, 5):
        J, B = dynamics.jacobian(q), dynamics.mass_matrix(q)
        P = static_nullspace_projector(J)
        np.testing.assert_allclose(P @ J.T, 0.0, atol=1e-12)  # P Jᵀ = 0: no task wrench passes
        np.testing.assert_allclose(P @ P, P, atol=1e-12)
        np.testing.assert_allclose(J @ P, 0.0, atol=1e-12)  # null-space velocities keep the hand
        tau0 = rng.normal(0.0, 10.0, N)
        joint_acceleration = np.linalg.solve(B, P @ tau0)
        # ...but a null-space torque accelerates the hand: J B⁻¹ P τ₀ ≠ 0. Measured: 15–42 %
        # of the joint acceleration it causes (relative to ‖J‖) reaches the hand.
        share = np.linalg.norm(J @ joint_acceleration) / (np.linalg.norm(J, 2)
                                                          * np.linalg.norm(joint_acceleration))
        assert share > 0.05
        # The dynamically consistent projector I − Jᵀ (J B⁻¹ Jᵀ)⁻¹ J B⁻¹ would not.
        Binv_Jt = np.linalg.solve(B, J.T)
        P_dc = np.eye(N) - J.T @ np.linalg.solve(J @ Binv_Jt, Binv_Jt.T)
        assert np.linalg.norm(J @ np.linalg.solve(B, P_dc @ tau0)) < 1e-9 * np.linalg.norm(tau0)


def test_controller_ports_match_the_null_space_controller(model, reference):
    cartesian = _cartesian(model, reference)
    inputs = {cartesian.get_input_port(i).get_name() for i in range(cartesian.num_input_ports())}
    assert inputs == {"estimated_state", "X_WE_desired", "V_WE_desired", "q_desired"}
    for diagram in (_pid(model, reference), _inverse_dynamics(model, reference)):
        assert diagram.num_input_ports() == 1
        assert diagram.GetInputPort("estimated_state").size() == 2 * N
        assert diagram.GetOutputPort("tau").size() == N
        # The integral is digital, at the control period (module docstrings say why).
        assert diagram.CreateDefaultContext().num_discrete_state_groups() >= 1


# ---------------------------------------------------------------------- PID tuning
def test_pole_placement_puts_a_triple_pole_at_minus_omega():
    kp, ki, kd = pole_placement_gains(np.array([2.0]), 40.0)
    roots = np.roots([2.0, kd[0], kp[0], ki[0]])
    np.testing.assert_allclose(roots, -40.0, atol=0.05)


def test_default_pid_gains_are_the_tuning_result():
    result = tune_joint_pid(bandwidths=(20.0, 40.0, 60.0))
    assert result.bandwidth_rad_s == 40.0
    kp, ki, kd = Scenario(controller=JointPidConfig()).resolved().controller.gains(N)
    np.testing.assert_allclose(result.kp, kp)
    np.testing.assert_allclose(result.ki, ki)
    np.testing.assert_allclose(result.kd, kd)
    by_bandwidth = {trial.bandwidth_rad_s: trial for trial in result.trials}
    assert by_bandwidth[40.0].rms_position_error_m < 0.5 * by_bandwidth[20.0].rms_position_error_m
    assert by_bandwidth[60.0].spectral_radius > 1.0  # fails the 2-period delay margin
    assert by_bandwidth[40.0].torque_ratio < 0.9


def test_sampled_loop_model_predicts_instability(model):
    _, dynamics = model
    B = dynamics.mass_matrix(Q0)
    kp, ki, kd = _pid_gains()
    assert sampled_loop_spectral_radius(B, kp, ki, kd, H, delay_steps=0) < 1.0
    assert sampled_loop_spectral_radius(B, -kp, ki, kd, H, delay_steps=0) > 1.0
    assert sampled_loop_spectral_radius(B, 50 * kp, ki, 50 * kd, H, delay_steps=0) > 1.0


# ---------------------------------------------------------------------- configs
@pytest.mark.parametrize("config, field", [
    (iiwa_pid_config(kp=[1.0, 2.0]), "controller.kp"),
    (iiwa_pid_config(kp=[0.0]), "controller.kp"),
    (JointPidConfig(), "controller.kp"),  # unresolved: the arm's gains are not filled in
    (iiwa_pid_config(ki=[-1.0]), "controller.ki"),
    (iiwa_pid_config(kd=[float("nan")]), "controller.kd"),
    (iiwa_pid_config(period_s=0.0), "controller.period_s"),
    (iiwa_pid_config(model_payload=PayloadConfig(mass_kg=-1.0)), "payload.mass_kg"),
    (iiwa_pid_config(reference=JointReferenceConfig(step_s=0.1)), "reference.step_s"),
    (iiwa_pid_config(reference=JointReferenceConfig(task_feedback_gain=0.0)),
     "reference.task_feedback_gain"),
    (iiwa_pid_config(reference=JointReferenceConfig(task_feedback_gain=2000.0)),
     "reference.task_feedback_gain"),
    (iiwa_pid_config(reference=JointReferenceConfig(posture_gain=-1.0)), "reference.posture_gain"),
    (iiwa_pid_config(reference=JointReferenceConfig(damping=-1e-3)), "reference.damping"),
    (JointInverseDynamicsConfig(kp=[-1.0]), "controller.kp"),
    (JointInverseDynamicsConfig(kd=[1.0] * 8), "controller.kd"),
    (JointInverseDynamicsConfig(period_s=-1e-3), "controller.period_s"),
    (iiwa_cartesian_config(K=[100.0] * 5), "controller.K"),
    (CartesianImpedanceConfig(D=[100.0, 100.0, 100.0, 10.0, 10.0, 0.0]), "controller.D"),
    (iiwa_cartesian_config(k_n=[1.0, 2.0, 3.0]), "controller.k_n"),
    (iiwa_cartesian_config(d_n=[-1.0]), "controller.d_n"),
])
def test_config_validate_names_the_field(config, field):
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        config.validate(N)


def test_configs_defaults_are_valid_and_load_from_yaml():
    for schema in (JointPidConfig, JointInverseDynamicsConfig, CartesianImpedanceConfig):
        Scenario(controller=schema()).resolved().controller.validate(N)
    JointReferenceConfig().validate()
    pid = yaml_load_typed(schema=JointPidConfig,
                          data="kp: [100.0]\nreference: {posture_gain: 1.0}\n")
    assert pid.kp == [100.0] and pid.reference.posture_gain == 1.0
    assert pid.kd == JointPidConfig().kd
    cartesian = yaml_load_typed(schema=CartesianImpedanceConfig,
                                data="K: [1, 2, 3, 4, 5, 6]\nmodel_payload: {mass_kg: 2.0}\n")
    assert cartesian.K == [1, 2, 3, 4, 5, 6] and cartesian.model_payload.mass_kg == 2.0
    with pytest.raises(ValueError, match="controller.kp"):
        make_joint_pid_controller(iiwa_pid_config(kp=[-1.0]), None, N)
