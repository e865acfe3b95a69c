"""The arithmetic of one tick of the law for r = 1, compiled with numba.

`control.law` computes the null-space impedance law with numpy. On arrays of 7 entries each
numpy call costs a microsecond or more of overhead, and a tick makes about a hundred of them;
this kernel does the same arithmetic in one compiled call, from the model's terms to the
torque before the limits on the command, with the task error, the joint-limit avoidance
and the test of whether a limit on the command acts. It covers the common case: a
one-dimensional null space (r = n − m = 1), the undamped law (σ_min(J B^-1/2) at or above
the damping threshold) and diagonal gains; at rest (q̇ = 0) the law passes q as both points
of the central difference with a factor 0, so that Ż# = Ḃ = 0 as in the numpy law.
Everything else, and every step where the kernel declines (it returns `ok = False`), is the
numpy law's.

The formulas are those of `control.law` and `control.nullspace`, term by term, in the
same order; only the floating-point rounding differs (tests/test_law_kernel.py pins the two
to 1e-9 relative). numba's linear algebra is LAPACK's, through SciPy.

The kernel compiles on its first call in a process (a few seconds), and numba caches the
machine code beside this file (or in NUMBA_CACHE_DIR) for later processes.
"""

from __future__ import annotations

import numpy as np
from numba import float64, njit, types

from nsimp_drake.control.limits import ControllerLimits

_VECTOR, _MATRIX, _STACK = (types.Array(float64, dimensions, "A", readonly=True)
                            for dimensions in (1, 2, 3))
# One signature, in which every array may have any memory layout (Drake returns some
# column-major, and the law passes slices) and be read-only (a context's values are):
# one compilation covers every call.
_SIGNATURE = (_MATRIX, _VECTOR, _VECTOR, _MATRIX, _VECTOR, _STACK, _STACK, float64,
              _VECTOR, _VECTOR, _MATRIX, _MATRIX, *[_VECTOR] * 8, _MATRIX)

__all__ = ["ESTIMATOR_CODES", "kernel_constants", "r1_law_kernel"]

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
    generalized_cross_product`), and False where J has lost rank (|z| ≤ 1e-12 of Hadamard's
    bound)."""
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


@njit(cache=True)
def _orientation_error(R_WEd: np.ndarray, R_WE: np.ndarray) -> np.ndarray:
    """e_o = 2 ε of R_d R_eᵀ's unit quaternion (η, ε) with η ≥ 0 (`orientation.
    orientation_error`), by the branch on the largest of the trace and the diagonal that
    Drake's RotationMatrix::ToQuaternion takes."""
    M = R_WEd @ R_WE.T
    trace = M[0, 0] + M[1, 1] + M[2, 2]
    if trace >= M[0, 0] and trace >= M[1, 1] and trace >= M[2, 2]:
        w, x, y, z = 1.0 + trace, M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]
    elif M[0, 0] >= M[1, 1] and M[0, 0] >= M[2, 2]:
        w, x, y, z = (M[2, 1] - M[1, 2], 1.0 - (trace - 2.0 * M[0, 0]), M[0, 1] + M[1, 0],
                      M[0, 2] + M[2, 0])
    elif M[1, 1] >= M[2, 2]:
        w, x, y, z = (M[0, 2] - M[2, 0], M[0, 1] + M[1, 0], 1.0 - (trace - 2.0 * M[1, 1]),
                      M[1, 2] + M[2, 1])
    else:
        w, x, y, z = (M[1, 0] - M[0, 1], M[0, 2] + M[2, 0], M[1, 2] + M[2, 1],
                      1.0 - (trace - 2.0 * M[2, 2]))
    scale = (-2.0 if w < 0.0 else 2.0) / np.sqrt(w * w + x * x + y * y + z * z)
    return np.array((x * scale, y * scale, z * scale))


def kernel_constants(n: int, m: int, diagonal: dict[str, np.ndarray], estimator: str,
                     threshold: float, limits: ControllerLimits | None) -> np.ndarray:
    """The law's constants as the kernel reads them, one (12, max(n, 5)) array, zero-padded:
    the gain diagonals D_v, K_v (m), K_I, K_γ (n) (from `diagonal`, by gain name); the rows
    [margin_lower; margin_upper; position_lower; position_upper; onset_speed; effort;
    torque_step] (7, n) of `limits`, ±inf where one is off (all of them for None); and [D_ν,
    the `ESTIMATOR_CODES` value, the damping threshold (≤ 0: no σ), the avoidance's margin δ
    (< 0: none) and stiffness k]."""
    inf = np.full(n, np.inf)
    constants = np.zeros((12, max(n, 5)))
    constants[0, :m], constants[1, :m] = diagonal["D_v"], diagonal["K_v"]
    constants[2, :n], constants[3, :n] = diagonal["K_I"], diagonal["K_gamma"]
    margin, stiffness = -1.0, 0.0
    constants[4:11, :n] = (-inf, inf, -inf, inf, inf, inf, inf)
    if limits is not None:
        if limits.margin is not None:
            margin, stiffness = limits.margin, limits.stiffness
            constants[4, :n], constants[5, :n] = limits.margin_lower, limits.margin_upper
        constants[6, :n] = limits.limits.position_lower
        constants[7, :n] = limits.limits.position_upper
        for row, value in ((8, None if limits.velocity_onset is None else limits.onset_speed),
                           (9, limits.effort), (10, limits.torque_step)):
            if value is not None:
                constants[row, :n] = value
    constants[11, :5] = (diagonal["D_nu"][0], ESTIMATOR_CODES[estimator], threshold, margin,
                         stiffness)
    return constants


@njit(_SIGNATURE, cache=True)
def r1_law_kernel(B, Cv, g, J, Jdot_v, B_points, J_points, factor, q, v, X_WEd, X_WE, v_d, a_d,
                  q_d, estimator_state, tau_ext, K_q, D_q, tau_previous, constants):
    """One tick of `NullSpaceImpedanceLaw.evaluate` for r = 1 (module docstring).

    Arguments, in the law's units: the model terms at (q, v) (B, C q̇, g, J (m, n) and J̇ q̇
    linear first), B (2, n, n) and J (2, m, n) at the central difference's points
    q ± h v/|v| and its factor |v|/(2h), the state q, v, the desired and the model's pose of
    E as [R | p] (3, 4) [m], the desired velocity and acceleration (linear first, m), q_d,
    the estimator state, τ_ext (zeros when not read), the diagonals of K_q and D_q, the last
    command (NaN: none), and the law's constants (`kernel_constants`).

    Returns (ok, τ before the limits, estimator rate, γ, e_t, e_v, ν, σ, the avoidance's
    torque through the null space (max |B z Λ⁻¹ zᵀ τ_jl|, 0 where it does not act), and
    whether a limit on the command may act, so that `limit_command` must run).
    ok is False (and the rest undefined) where the law is not this kernel's: σ below the
    threshold, or J without full rank at one of the three points.
    """
    n, m = q.size, J.shape[0]
    D_v, K_v, K_I, K_gamma = constants[0, :m], constants[1, :m], constants[2, :n], constants[3, :n]
    limit_table = constants[4:11, :n]
    D_nu, estimator, threshold = constants[11, 0], int(constants[11, 1]), constants[11, 2]
    margin, stiffness = constants[11, 3], constants[11, 4]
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
        return False, empty, empty, empty, empty, empty, 0.0, sigma, 0.0, True
    z, z_sharp, inertia, full_rank = _null_vector_and_inverse(J, B)
    _, z_sharp_plus, _, plus_rank = _null_vector_and_inverse(J_points[0], B_plus)
    _, z_sharp_minus, _, minus_rank = _null_vector_and_inverse(J_points[1], B_minus)
    if not (full_rank and plus_rank and minus_rank):
        return False, empty, empty, empty, empty, empty, 0.0, sigma, 0.0, True
    z_sharp_dot = (z_sharp_plus - z_sharp_minus) * factor
    B_dot = (B_plus - B_minus) * factor
    nu = z_sharp @ v

    e_t = np.empty(m)
    e_t[:3] = X_WEd[:, 3] - X_WE[:, 3]
    if m == 6:
        e_t[3:] = _orientation_error(np.ascontiguousarray(X_WEd[:, :3]),
                                     np.ascontiguousarray(X_WE[:, :3]))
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
    posture = K_q * (q_d - q) - D_q * v
    through = 0.0  # the avoidance's share of the null-space torque (limits.avoidance_torque)
    if margin >= 0.0 and (np.any(q < limit_table[0]) or np.any(q > limit_table[1])):
        tau_jl = stiffness * (np.maximum(0.0, margin - (q - limit_table[2]))
                              - np.maximum(0.0, margin - (limit_table[3] - q)))
        posture = posture + tau_jl
        through = np.max(np.abs(B @ (z * ((z @ tau_jl) / inertia))))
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
    # The tests of limits.limit_command, each with its own comparison (NaN compares false).
    may_limit = (np.any(np.abs(v) > limit_table[4]) or np.any(np.abs(tau) > limit_table[5])
                 or np.any(np.abs(tau - tau_previous) > limit_table[6]))
    return True, tau, rate, gamma, e_t, e_v, nu, sigma, through, may_limit
