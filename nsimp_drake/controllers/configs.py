"""Typed settings of every controller a scenario can choose, by YAML tag: the null-space
impedance controller, and the baselines (joint-space PID, joint-space inverse dynamics,
and Cartesian impedance with a static, kinematic null-space projection).

Each config is a dataclass loadable with `pydrake.common.yaml.yaml_load_typed`, with a
`validate()` that raises FieldError naming the field and its allowed range.

A per-joint gain list holds either n values (one per joint) or one value meaning "all
joints"; `joint_vector(name, values, n)` expands and checks it. Gains that belong to an
arm (the joint PID's tuned gains, the Cartesian impedance's damping) are empty by default,
meaning the arm's own: `experiments.scenario.Scenario.resolved` fills them in.
"""

# No `from __future__ import annotations`: yaml_load_typed reads real annotation types.
from dataclasses import dataclass, field
from typing import Union

import numpy as np

from nsimp_drake.arms.payload import PayloadConfig
from nsimp_drake.control.cartesian_impedance import CartesianImpedanceGains
from nsimp_drake.control.gains import NullSpaceImpedanceGains
from nsimp_drake.control.law import ESTIMATORS
from nsimp_drake.validation import check_choice, check_number, check_vector

__all__ = [
    "ControllerConfig",
    "NullSpaceImpedanceConfig",
    "JointReferenceConfig",
    "JointPidConfig",
    "JointInverseDynamicsConfig",
    "CartesianImpedanceConfig",
    "joint_vector",
    "task_dimension",
]


def _values(values: list[float]) -> list[float]:
    return field(default_factory=lambda: list(values))


def joint_vector(name: str, values, n: int, *, allow_zero: bool = True) -> np.ndarray:
    """`values` (1 or n entries) as an (n,) array; FieldError naming `name` if invalid.

    Every entry must be finite and >= 0 (> 0 with `allow_zero=False`).
    """
    return check_vector(name, values, n, 0.0, low_open=not allow_zero, broadcast=True)


def _check_period(path: str, value: float) -> None:
    check_number(path, value, 0.0, 0.1, low_open=True, unit="s")


@dataclass
class NullSpaceImpedanceConfig:
    """The null-space impedance controller of DESIGN.md §2."""

    # Control period [s] (torque interfaces such as KUKA's FRI and Franka's FCI run at 1 ms).
    period_s: float = 1e-3
    # Task size: 6 tracks the full pose, 3 the position only.
    task_dimension: int = 6
    # Disturbance estimator: momentum (no sensor), measured (joint torque sensor), off, literal.
    estimator: str = "momentum"
    # Gains; the defaults are the seed article's table.
    gains: NullSpaceImpedanceGains = field(default_factory=NullSpaceImpedanceGains)
    # The payload the controller's model knows about (none by default).
    model_payload: PayloadConfig = field(default_factory=PayloadConfig)

    def validate(self, n: int) -> None:
        """Raises FieldError naming the field and its allowed range (n joints)."""
        _check_period("controller.period_s", self.period_s)
        check_choice("controller.task_dimension", self.task_dimension, (3, 6))
        check_choice("controller.estimator", self.estimator, ESTIMATORS)
        self.gains.matrices(n, self.task_dimension)
        self.model_payload.validate("controller.model_payload")


@dataclass
class JointReferenceConfig:
    """Differential IK that turns the end-effector trajectory into a joint reference.

    `q̇ = J⁺_λ (V_d + k_task e_t) + N k_posture (q_d − q)`, integrated with RK4 (see
    `nsimp_drake.controllers.joint_reference`); `J⁺_λ` is the damped least-squares inverse and
    `N = I − J⁺ J` the orthogonal projector onto null(J) of the kinematic pseudo-inverse.
    """

    # RK4 integration step and knot spacing of the reference [s], in (0, 0.01].
    step_s: float = 1e-3
    # Task-space feedback gain on the pose error e_t = [p_d − p; e_o] [1/s], in (0, 1/step_s];
    # it removes the drift of the integration (the error decays as e^(−k t)).
    task_feedback_gain: float = 20.0
    # Null-space posture gain toward q_d [1/s], >= 0: the same posture preference as the
    # null-space impedance controller, as a first-order pull inside null(J).
    posture_gain: float = 2.0
    # Damping λ of the damped least squares [m, rad: same units as the singular values of J],
    # >= 0; small, so that far from singularities J J⁺_λ = I to (λ/σ_min)².
    damping: float = 1e-4

    def validate(self, path: str = "controller.reference") -> None:
        """Raises FieldError naming the field and its allowed range."""
        step = check_number(f"{path}.step_s", self.step_s, 0.0, 0.01, low_open=True, unit="s")
        check_number(f"{path}.task_feedback_gain", self.task_feedback_gain, 0.0, 1.0 / step,
                     low_open=True, unit="1/s")
        check_number(f"{path}.posture_gain", self.posture_gain, 0.0, 1.0 / step, unit="1/s")
        check_number(f"{path}.damping", self.damping, 0.0, 0.1)


class _JointGains:
    """Validation and access shared by the joint-space configs (fields period_s, kp, ki, kd,
    model_payload, reference)."""

    def validate(self, n: int) -> None:
        """Raises FieldError naming the field and its allowed range (n joints)."""
        _check_period("controller.period_s", self.period_s)
        joint_vector("controller.kp", self.kp, n, allow_zero=False)
        joint_vector("controller.ki", self.ki, n)
        joint_vector("controller.kd", self.kd, n)
        self.model_payload.validate("controller.model_payload")
        self.reference.validate()

    def gains(self, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(kp, ki, kd) as (n,) arrays, validated."""
        self.validate(n)
        return (joint_vector("kp", self.kp, n), joint_vector("ki", self.ki, n),
                joint_vector("kd", self.kd, n))


@dataclass
class JointPidConfig(_JointGains):
    """Decentralized joint-space PID with no model (no gravity compensation): the article's
    baseline. It tracks a joint reference made by differential IK from the end-effector
    trajectory; its integral term takes up gravity.

    τ = kp (q_ref − q) + ki ∫ (q_ref − q) dt + kd (q̇_ref − q̇)   (Drake's PidController).
    """

    # Control period [s]; must equal the plant's time step (the torque is computed from the
    # sampled state each step, with no added delay).
    period_s: float = 1e-3
    # Proportional gains [N m/rad], n entries or 1 for all joints; empty means the arm's
    # tuned gains (experiments.pid_tuning).
    kp: list[float] = field(default_factory=list)
    # Integral gains [N m/(rad s)], n entries or 1 for all joints; empty: the arm's.
    ki: list[float] = field(default_factory=list)
    # Derivative gains [N m s/rad], n entries or 1 for all joints; empty: the arm's.
    kd: list[float] = field(default_factory=list)
    # Payload in the controller's model: unused by the PID (kept for symmetry; the
    # reference IK is kinematic and does not depend on it).
    model_payload: PayloadConfig = field(default_factory=PayloadConfig)
    # The differential IK that makes the joint reference.
    reference: JointReferenceConfig = field(default_factory=JointReferenceConfig)


@dataclass
class JointInverseDynamicsConfig(_JointGains):
    """Joint-space inverse dynamics (computed torque) with Drake's InverseDynamicsController:
    τ = B(q) [q̈_ref + kp (q_ref − q) + ki ∫ (q_ref − q) + kd (q̇_ref − q̇)] + C q̇ + g,
    on the controller's model. The gains act on accelerations, so they are the same for
    every joint. Defaults: a triple closed-loop pole at −20 rad/s per joint, (s + 20)³ =
    s³ + 60 s² + 1200 s + 8000, near the article's task-space bandwidth √500 ≈ 22 rad/s.
    """

    # Control period [s]; must equal the plant's time step.
    period_s: float = 1e-3
    # Position gains [1/s², i.e. (rad/s²)/rad], n entries or 1 for all joints.
    kp: list[float] = _values([1200.0])
    # Integral gains [1/s³], n entries or 1 for all joints; 0 turns the integral off.
    ki: list[float] = _values([8000.0])
    # Velocity gains [1/s], n entries or 1 for all joints.
    kd: list[float] = _values([60.0])
    # The payload the controller's model knows about (none by default).
    model_payload: PayloadConfig = field(default_factory=PayloadConfig)
    # The differential IK that makes the joint reference.
    reference: JointReferenceConfig = field(default_factory=JointReferenceConfig)


@dataclass
class CartesianImpedanceConfig:
    """Cartesian impedance with a static null-space projection (the law of the KUKA and
    Franka Cartesian impedance examples):
    τ = Jᵀ (K e − D ẋ) + (I − Jᵀ J^{T+}) (k_n (q_d − q) − d_n q̇) + C q̇ + g,
    J^{T+} = pinv(Jᵀ), e = [p_d − p; e_o], ẋ = J q̇ − v_d (linear first).

    Default gains: K = 3000 N/m and 300 N m/rad, a stiff setting for a lightweight arm
    (KUKA's Sunrise Cartesian impedance mode caps them at 5000 N/m and 300 N m/rad).
    Critical damping of the task-space inertia Λ(q) = (J B⁻¹ Jᵀ)⁻¹ would need gains that
    change with q; fixed gains cannot do it. So D, when left empty, is D = 2 √(K Λ̄) with Λ̄
    the mean of the translational and of the rotational diagonal entries of Λ at the arm's
    default posture, rounded to 2 digits (`arms.model_file.critical_cartesian_damping`).
    k_n and d_n equal the null-space impedance controller's K_q and D_q, so both controllers
    hold the same posture preference.
    """

    # Control period [s]; must equal the plant's time step.
    period_s: float = 1e-3
    # Stiffness diagonal: translational [N/m] x3, then rotational [N m/rad] x3 (6 entries).
    K: list[float] = _values([3000.0, 3000.0, 3000.0, 300.0, 300.0, 300.0])
    # Damping diagonal: translational [N s/m] x3, then rotational [N m s/rad] x3 (6 entries);
    # empty means critical damping on the arm's task-space inertia (class docstring).
    D: list[float] = field(default_factory=list)
    # Null-space joint stiffness k_n [N m/rad], n entries or 1 for all joints.
    k_n: list[float] = _values([40.0])
    # Null-space joint damping d_n [N m s/rad], n entries or 1 for all joints.
    d_n: list[float] = _values([10.0])
    # The payload the controller's model knows about (none by default).
    model_payload: PayloadConfig = field(default_factory=PayloadConfig)

    def validate(self, n: int) -> None:
        """Raises FieldError naming the field and its allowed range (n joints)."""
        _check_period("controller.period_s", self.period_s)
        check_vector("controller.K", self.K, 6, 0.0, low_open=True)
        check_vector("controller.D", self.D, 6, 0.0, low_open=True)
        joint_vector("controller.k_n", self.k_n, n)
        joint_vector("controller.d_n", self.d_n, n)
        self.model_payload.validate("controller.model_payload")

    def gains(self, n: int) -> CartesianImpedanceGains:
        """The gain diagonals for n joints, validated."""
        self.validate(n)
        return CartesianImpedanceGains(
            K=np.asarray(self.K, float), D=np.asarray(self.D, float),
            k_n=joint_vector("controller.k_n", self.k_n, n),
            d_n=joint_vector("controller.d_n", self.d_n, n))


ControllerConfig = Union[NullSpaceImpedanceConfig, JointPidConfig, JointInverseDynamicsConfig,
                         CartesianImpedanceConfig]
"""A controller variant, chosen in YAML by its tag, e.g. `controller: !JointPidConfig {}`."""


def task_dimension(controller: ControllerConfig) -> int:
    """The task size a controller tracks: its own for the null-space controller, else 6."""
    return controller.task_dimension if isinstance(controller, NullSpaceImpedanceConfig) else 6
