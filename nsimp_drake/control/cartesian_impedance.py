"""Cartesian impedance with a static null-space projection: the law widely used on Franka
and KUKA arms (e.g. franka_ros' cartesian_impedance_example_controller), as a baseline.

    τ = Jᵀ (K e − D ẋ) + P (k_n (q_d − q) − d_n q̇) + C(q, q̇) q̇ + g(q),
    P = I − Jᵀ J^{T+},   J^{T+} = pinv(Jᵀ)   (kinematic, Moore–Penrose),

with J the geometric Jacobian of E, linear rows first (`ArmDynamics.terms`), the pose error
e = [p_d − p; e_o] (`orientation_error`, e_o = 2ε of R_d R_eᵀ) and ẋ = J q̇ − v_d, the
task velocity *error* (v_d = [ṗ_d; ω_d], linear first, from the Drake-ordered input via
`linear_first`). The classic regulation law damps ẋ = J q̇ itself, which drags against
every commanded motion; to track a moving pose we damp the velocity error instead. There
is no feedforward of the task acceleration and no inertia shaping: that is the law.

The projector. Since pinv(Jᵀ) = (J Jᵀ)⁻¹ J, P = I − Jᵀ (J Jᵀ)⁻¹ J = I − J⁺ J: the
orthogonal projector onto null(J). It satisfies P Jᵀ = 0 (no null-space torque is a
Jᵀ-image of a task wrench) and J P = 0 (kinematically, null-space *velocities* do not
move the hand), but it is not dynamically consistent: J B⁻¹ P τ₀ ≠ 0 in general, so a
null-space torque (the posture term, or an external push in the null space) accelerates
the hand. The dynamically consistent projector would use J^{T+} = (J B⁻¹ Jᵀ)⁻¹ J B⁻¹.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform

from nsimp_drake.control.model_terms import DynamicsTerms
from nsimp_drake.control.orientation import orientation_error

__all__ = [
    "CartesianImpedanceGains",
    "CartesianImpedanceStep",
    "cartesian_impedance_torque",
    "static_nullspace_projector",
]


@dataclass(frozen=True)
class CartesianImpedanceGains:
    """Diagonals of the gains: K, D (6, linear first) and k_n, d_n (n). Not range-checked."""

    K: np.ndarray  # [N/m x3, N m/rad x3]
    D: np.ndarray  # [N s/m x3, N m s/rad x3]
    k_n: np.ndarray  # [N m/rad], (n,)
    d_n: np.ndarray  # [N m s/rad], (n,)


@dataclass(frozen=True)
class CartesianImpedanceStep:
    """One evaluation of the law."""

    tau: np.ndarray  # joint torque [N m], (n,)
    e_t: np.ndarray  # pose error [p_d − p; e_o] [m; rad], (6,)
    e_v: np.ndarray  # velocity error v_d − J q̇ [m/s; rad/s], (6,) (= −ẋ)
    tau_nullspace: np.ndarray  # P (k_n (q_d − q) − d_n q̇) [N m], (n,)
    p_WE: np.ndarray  # E's position in the model [m], (3,)


def static_nullspace_projector(J: np.ndarray) -> np.ndarray:
    """P = I − Jᵀ pinv(Jᵀ) (n, n), the static (kinematic) null-space projector of the law."""
    n = J.shape[1]
    return np.eye(n) - J.T @ np.linalg.pinv(J.T)


def cartesian_impedance_torque(terms: DynamicsTerms, q: np.ndarray, v: np.ndarray,
                               X_WEd: RigidTransform, V_WEd: np.ndarray, q_d: np.ndarray,
                               gains: CartesianImpedanceGains) -> CartesianImpedanceStep:
    """The law of the module docstring at (q [rad], v = q̇ [rad/s]).

    Args:
      terms: the model's `DynamicsTerms` at (q, v) (J linear first).
      X_WEd: desired pose of E in W.
      V_WEd: desired velocity [ṗ_d; ω_d] in W, LINEAR FIRST [m/s; rad/s], (6,).
      q_d: preferred posture [rad], (n,).
      gains: the gain diagonals.
    """
    J = terms.J
    e_t = np.concatenate((X_WEd.translation() - terms.X_WE.translation(),
                          orientation_error(X_WEd.rotation(), terms.X_WE.rotation())))
    e_v = np.asarray(V_WEd, float) - J @ v
    task_wrench = gains.K * e_t + gains.D * e_v  # K e − D ẋ with ẋ = J q̇ − v_d = −e_v
    tau_nullspace = static_nullspace_projector(J) @ (gains.k_n * (q_d - q) - gains.d_n * v)
    tau = J.T @ task_wrench + tau_nullspace + terms.Cv + terms.g
    return CartesianImpedanceStep(tau=tau, e_t=e_t, e_v=e_v, tau_nullspace=tau_nullspace,
                                  p_WE=terms.X_WE.translation())
