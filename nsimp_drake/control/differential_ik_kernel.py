"""The joint-space baselines' differential IK (`controllers.joint_reference`), compiled.

The joint reference integrates q̇ = J⁺_λ (V_d + k_task e_t) + N k_posture (q_d − q) with RK4
at 1 ms: four evaluations a step, 10⁵ for the seed benchmark's 25.5 s. In numpy on the
plant each costs about 50 µs, most of it the Python around the SVD and the plant's calls;
here one evaluation is one compiled call on the model's table (`rigid_body_kernel`), with the
same formula (the SVD, the damped inverse from it and the row space's projector) in the same
order, and `differential_ik_path` runs the whole RK4 in one call, on the desired poses
sampled beforehand. tests/test_baselines.py pins both to the numpy formula.
"""

from __future__ import annotations

import numpy as np
from numba import float64, int64, njit

from nsimp_drake.control.rigid_body_kernel import (
    ANY_MATRIX as _MATRIX,
    ANY_STACK as _STACK,
    ANY_VECTOR as _VECTOR,
    mass_matrix_and_jacobian_at,
)
from nsimp_drake.control.small_matrix_kernel import orientation_error

__all__ = ["differential_ik_path", "differential_ik_rate"]


@njit(cache=True)
def _rate(table, q, q_d, p_d, R_d, V_d, task_gain, posture_gain, damping, m):
    _, J, X_WE = mass_matrix_and_jacobian_at(table, q)
    e_t = np.empty(6)
    e_t[:3] = p_d - X_WE[:, 3]
    e_t[3:] = orientation_error(R_d, X_WE[:, :3])
    V_command = (V_d + task_gain * e_t)[:m]
    U, S, Vt = np.linalg.svd(np.ascontiguousarray(J[:m]))
    row_space = np.ascontiguousarray(Vt[:m])
    row_space_T = np.ascontiguousarray(row_space.T)
    # J⁺_λ V = V_m diag(S / (S² + λ²)) Uᵀ V, and N = I − V_m V_mᵀ.
    scaled = (S / (S * S + damping * damping)) * (np.ascontiguousarray(U.T) @ V_command)
    posture = posture_gain * (q_d - q)
    return row_space_T @ scaled + posture - row_space_T @ (row_space @ posture)


@njit((_MATRIX, _VECTOR, _VECTOR, _VECTOR, _MATRIX, _VECTOR, float64, float64, float64, int64),
      cache=True)
def differential_ik_rate(table, q, q_d, p_d, R_d, V_d, task_gain, posture_gain, damping, m):
    """q̇ [rad/s] at q [rad] toward the desired position p_d [m], rotation R_d (3, 3) and
    velocity V_d (linear first, 6) [m/s; rad/s], on the first `m` task rows; the gains
    [1/s] and the damping λ of `JointReferenceConfig`, q_d the preferred posture [rad]."""
    return _rate(table, q, q_d, p_d, R_d, V_d, task_gain, posture_gain, damping, m)


@njit((_MATRIX, _VECTOR, _VECTOR, _VECTOR, _MATRIX, _STACK, _MATRIX, float64, float64, float64,
       int64), cache=True)
def differential_ik_path(table, times, q0, q_d, p_d, R_d, V_d, task_gain, posture_gain, damping,
                         m):
    """The knots (q (K, n) [rad], q̇ (K, n) [rad/s]) of the differential IK integrated by RK4
    from q0 at times[0] over the K = `times.size` times [s], as `controllers.joint_reference.
    make_joint_reference` does step by step. The desired pose and velocity come sampled,
    three per step: row 3k at times[k], 3k + 1 at times[k] + h/2 (k2 and k3) and 3k + 2 at
    times[k] + h (k4), h = times[k + 1] − times[k] (p_d (3K − 2, 3), R_d (3K − 2, 3, 3),
    V_d linear first (3K − 2, 6); the last step's k1 is row 3(K − 1)). The other arguments
    are `differential_ik_rate`'s."""
    steps, n = times.size - 1, q0.size
    q_knots, v_knots = np.empty((steps + 1, n)), np.empty((steps + 1, n))
    gains = (task_gain, posture_gain, damping, m)
    q = q0.copy()
    k1 = _rate(table, q, q_d, p_d[0], R_d[0], V_d[0], *gains)
    for k in range(steps):
        h = times[k + 1] - times[k]
        q_knots[k], v_knots[k] = q, k1
        middle, end = 3 * k + 1, 3 * k + 2
        k2 = _rate(table, q + 0.5 * h * k1, q_d, p_d[middle], R_d[middle], V_d[middle], *gains)
        k3 = _rate(table, q + 0.5 * h * k2, q_d, p_d[middle], R_d[middle], V_d[middle], *gains)
        k4 = _rate(table, q + h * k3, q_d, p_d[end], R_d[end], V_d[end], *gains)
        q = q + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        k1 = _rate(table, q, q_d, p_d[end + 1], R_d[end + 1], V_d[end + 1], *gains)
    q_knots[steps], v_knots[steps] = q, k1
    return q_knots, v_knots
