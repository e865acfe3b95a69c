"""The arithmetic of one tick of the law for r = 1, compiled with numba.

`control.law` computes the null-space impedance law with numpy. On arrays of 7 entries each
numpy call costs a microsecond or more of overhead, and a tick makes about a hundred of them;
this kernel does the same arithmetic in one compiled call. It covers the common case: a
one-dimensional null space (r = n − m = 1), the undamped law (σ_min(J B^-1/2) at or above
the damping threshold), a moving arm (q̇ ≠ 0) and diagonal gains. Everything else, and
every step where the kernel declines (it returns `ok = False`), is the numpy law's.

The formulas are those of `control.law` and `control.nullspace`, term by term, in the
same order; only the floating-point rounding differs (tests/test_law_kernel.py pins the two
to 1e-9 relative). numba's linear algebra is LAPACK's, through SciPy.

The kernel compiles on its first call in a process (a few seconds), and numba caches the
machine code beside this file (or in NUMBA_CACHE_DIR) for later processes.
"""

from __future__ import annotations

import numpy as np
from numba import float64, int64, njit, types

_VECTOR, _MATRIX, _STACK = (types.Array(float64, dimensions, "A", readonly=True)
                            for dimensions in (1, 2, 3))
# One signature, in which every array may have any memory layout (Drake returns some
# column-major, and the law passes slices) and be read-only (a context's values are):
# one compilation covers every call.
_SIGNATURE = (_MATRIX, _VECTOR, _VECTOR, _MATRIX, _VECTOR, _STACK, _STACK, float64,
              *[_VECTOR] * 11, _MATRIX, _MATRIX, float64, int64, float64)

__all__ = ["ESTIMATOR_CODES", "r1_law_kernel"]

ESTIMATOR_CODES = {"momentum": 0, "measured": 1, "literal": 2, "off": 3}
"""The kernel's integer for each estimator of `control.law.ESTIMATORS`."""


@njit(cache=True)
def _determinant(A: np.ndarray) -> float:
    """det(A) of a small square matrix, by Gaussian elimination with partial pivoting (as
    LAPACK's getrf); A is overwritten. Called 3n times a tick, where np.linalg.det's own
    overhead would cost more than the elimination."""
    size = A.shape[0]
    determinant = 1.0
    for column in range(size):
        pivot = column
        for row in range(column + 1, size):
            if abs(A[row, column]) > abs(A[pivot, column]):
                pivot = row
        if A[pivot, column] == 0.0:
            return 0.0
        if pivot != column:
            for k in range(column, size):
                A[column, k], A[pivot, k] = A[pivot, k], A[column, k]
            determinant = -determinant
        determinant *= A[column, column]
        for row in range(column + 1, size):
            ratio = A[row, column] / A[column, column]
            for k in range(column + 1, size):
                A[row, k] -= ratio * A[column, k]
    return determinant


@njit(cache=True)
def _unit_cross_product(J: np.ndarray) -> tuple[np.ndarray, bool]:
    """z/|z| for the generalized cross product z of J (n−1, n) (`nullspace.
    generalized_cross_product`), and False where J has lost rank (|z| ≤ 1e-12 Hadamard's bound)."""
    m, n = J.shape
    z = np.empty(n)
    minor = np.empty((m, m))
    for i in range(n):
        for row in range(m):
            k = 0
            for j in range(n):
                if j != i:
                    minor[row, k] = J[row, j]
                    k += 1
        z[i] = (1.0 if i % 2 == 0 else -1.0) * _determinant(minor)
    norm = np.sqrt(np.sum(z * z))
    bound = 1.0
    for row in range(m):
        bound *= np.sqrt(np.sum(J[row] * J[row]))
    return z / norm, norm > 1e-12 * bound


@njit(cache=True)
def _null_vector_and_inverse(J: np.ndarray, B: np.ndarray):
    """(z, z# = zᵀB/Λ, Λ = zᵀ B z, full rank) at one point (`nullspace.
    nullspace_inverse_and_inertia` for r = 1)."""
    z, full_rank = _unit_cross_product(J)
    Bz = B @ z
    inertia = Bz @ z
    return z, Bz / inertia, inertia, full_rank


@njit(_SIGNATURE, cache=True)
def r1_law_kernel(B, Cv, g, J, Jdot_v, B_points, J_points, factor, q, v, e_t, v_d, a_d, q_d,
                  estimator_state, tau_ext, posture_extra, K_q, D_q, task_gains, joint_gains,
                  D_nu, estimator, threshold):
    """One tick of `NullSpaceImpedanceLaw.evaluate` for r = 1 (module docstring).

    Arguments, in the law's units: the model terms at (q, v) (B, C q̇, g, J (m, n) and J̇ q̇
    linear first), B (2, n, n) and J (2, m, n) at the central difference's points
    q ± h v/|v| and its factor |v|/(2h), the state q, v, the task error e_t and the desired
    velocity and acceleration (linear first, m), q_d, the estimator state, τ_ext (zeros when
    not read), the avoidance torque added to the posture torque (zeros for none), the
    diagonals of K_q and D_q, [D_v; K_v] (2, m), [K_I; K_γ] (2, n) and D_ν, an
    `ESTIMATOR_CODES` value, and the damping threshold (≤ 0: no σ is computed).

    Returns (ok, τ, estimator rate, γ, e_v, ν, σ, z, Λ_ν): ok is False (and the rest
    undefined) where the law is not this kernel's: σ below the threshold, or J without full
    rank at one of the three points.
    """
    n = q.size
    D_v, K_v = task_gains[0], task_gains[1]
    K_I, K_gamma = joint_gains[0], joint_gains[1]
    B, J, v = np.ascontiguousarray(B), np.ascontiguousarray(J), np.ascontiguousarray(v)
    B_plus, B_minus = np.ascontiguousarray(B_points[0]), np.ascontiguousarray(B_points[1])
    B_inverse = np.linalg.inv(B)
    Binv_Jt = B_inverse @ J.T
    inverse_inertia = J @ Binv_Jt
    sigma = np.inf
    if threshold > 0.0:
        sigma = np.sqrt(max(np.linalg.eigvalsh(inverse_inertia)[0], 0.0))
    empty = np.empty(0)
    if not sigma >= threshold:
        return False, empty, empty, empty, empty, 0.0, sigma, empty, 0.0
    z, z_sharp, inertia, full_rank = _null_vector_and_inverse(J, B)
    _, z_sharp_plus, _, plus_rank = _null_vector_and_inverse(J_points[0], B_plus)
    _, z_sharp_minus, _, minus_rank = _null_vector_and_inverse(J_points[1], B_minus)
    if not (full_rank and plus_rank and minus_rank):
        return False, empty, empty, empty, empty, 0.0, sigma, empty, 0.0
    z_sharp_dot = (z_sharp_plus - z_sharp_minus) * factor
    B_dot = (B_plus - B_minus) * factor
    nu = z_sharp @ v

    if estimator == 0:
        gamma = estimator_state + K_I * (B @ v)
    elif estimator == 3:
        gamma = np.zeros(n)
    else:
        gamma = estimator_state.copy()
    J_sharp = Binv_Jt @ np.linalg.inv(inverse_inertia)
    e_v = v_d - J @ v
    u_v = a_d + D_v * e_v + K_v * e_t - J @ (B_inverse @ gamma)

    # μ_ν = zᵀ C z − Λ_ν ż# z with zᵀ C z = ½ zᵀ Ḃ z (nullspace.nullspace_coriolis).
    mu_nu = 0.5 * (z @ (B_dot @ z)) - inertia * (z_sharp_dot @ z)
    e_nu = -nu
    posture = K_q * (q_d - q) - D_q * v + posture_extra
    impedance = mu_nu * e_nu + D_nu * e_nu + z @ posture
    u_nu = impedance / inertia

    B_u_q = B @ (J_sharp @ (u_v - Jdot_v) + z * (u_nu - z_sharp_dot @ v))
    tau = B_u_q + Cv + g
    cross_term = B_inverse @ (J.T @ e_v) / K_gamma
    if estimator == 0:
        rate = -K_I * (gamma + B_u_q + B_dot @ v) - cross_term
    elif estimator == 1:
        rate = -K_I * (gamma + tau_ext) - cross_term
    elif estimator == 2:
        rate = -K_I * gamma + tau_ext + cross_term
    else:
        rate = np.zeros(n)
    return True, tau, rate, gamma, e_v, nu, sigma, z, inertia
