"""The joint-space baselines' differential IK (`controllers.joint_reference`), compiled.

The joint reference integrates q̇ = J⁺_λ (V_d + k_task e_t) + N k_posture (q_d − q) with RK4
at 1 ms: four evaluations a step, 10⁵ for the seed benchmark's 25.5 s. In numpy on the
plant each costs about 50 µs, most of it the Python around the SVD and the plant's calls;
here one evaluation is one compiled call on the model's table (`rigid_body_kernel`), with the
same formula (the SVD, the damped inverse from it and the row space's projector) in the same
order. tests/test_baselines.py pins it to the numpy formula.
"""

from __future__ import annotations

import numpy as np
from numba import float64, int64, njit

from nsimp_drake.control.law_kernel import _orientation_error
from nsimp_drake.control.rigid_body_kernel import (
    ANY_MATRIX as _MATRIX,
    ANY_VECTOR as _VECTOR,
    mass_matrix_and_jacobian_at,
)

__all__ = ["differential_ik_rate"]


@njit((_MATRIX, _VECTOR, _VECTOR, _VECTOR, _MATRIX, _VECTOR, float64, float64, float64, int64),
      cache=True)
def differential_ik_rate(table, q, q_d, p_d, R_d, V_d, task_gain, posture_gain, damping, m):
    """q̇ [rad/s] at q [rad] toward the desired position p_d [m], rotation R_d (3, 3) and
    velocity V_d (linear first, 6) [m/s; rad/s], on the first `m` task rows; the gains
    [1/s] and the damping λ of `JointReferenceConfig`, q_d the preferred posture [rad]."""
    _, J, X_WE = mass_matrix_and_jacobian_at(table, q)
    e_t = np.empty(6)
    e_t[:3] = p_d - X_WE[:, 3]
    e_t[3:] = _orientation_error(R_d, X_WE[:, :3])
    V_command = (V_d + task_gain * e_t)[:m]
    U, S, Vt = np.linalg.svd(np.ascontiguousarray(J[:m]))
    row_space = np.ascontiguousarray(Vt[:m])
    row_space_T = np.ascontiguousarray(row_space.T)
    # J⁺_λ V = V_m diag(S / (S² + λ²)) Uᵀ V, and N = I − V_m V_mᵀ.
    scaled = (S / (S * S + damping * damping)) * (np.ascontiguousarray(U.T) @ V_command)
    posture = posture_gain * (q_d - q)
    return row_space_T @ scaled + posture - row_space_T @ (row_space @ posture)
