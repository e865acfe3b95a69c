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
numpy law's. `r1_law_kernel` takes the model's terms as arguments; `r1_law_kernel_on_tree`
evaluates them itself, from the plant's table (`control.rigid_body_kernel`), in the same call.

The formulas are those of `control.law` and `control.nullspace`, term by term, in the
same order; only the floating-point rounding differs (tests/test_law_kernel.py pins the two
to 1e-9 relative). On these sizes plain loops beat numba's BLAS and LAPACK calls, so the
products, the inverses (Cholesky) and the null vector (a Householder QR) are loops
(`control.small_matrix_kernel`); only the eigenvalue behind σ is LAPACK's, through SciPy.

The kernel compiles on its first call in a process (a few seconds), and numba caches the
machine code beside this file (or in NUMBA_CACHE_DIR) for later processes.
"""

from __future__ import annotations

import numpy as np
from numba import float64, njit

from nsimp_drake.control.limits import ControllerLimits
from nsimp_drake.control.rigid_body_kernel import (
    ANY_MATRIX as _MATRIX,
    ANY_STACK as _STACK,
    ANY_VECTOR as _VECTOR,
    fill_terms,
    terms_at,
)
from nsimp_drake.control.small_matrix_kernel import (
    dot,
    matmul,
    matvec,
    orientation_error,
    spd_inverse,
    transposed_matvec,
    unit_cross_product,
)

# One signature, in which every array may have any memory layout (Drake returns some
# column-major, and the law passes slices) and be read-only (a context's values are):
# one compilation covers every call.
_SIGNATURE = (_MATRIX, _VECTOR, _VECTOR, _MATRIX, _VECTOR, _STACK, _STACK, float64,
              _VECTOR, _VECTOR, _MATRIX, _MATRIX, *[_VECTOR] * 8, _MATRIX)
_TREE_SIGNATURE = (_MATRIX, float64, _VECTOR, _VECTOR, _MATRIX, *[_VECTOR] * 8, _MATRIX)

__all__ = ["ESTIMATOR_CODES", "kernel_constants", "r1_law_kernel", "r1_law_kernel_on_tree"]

ESTIMATOR_CODES = {"momentum": 0, "measured": 1, "literal": 2, "off": 3}
"""The kernel's integer for each estimator of `control.law.ESTIMATORS`."""


@njit(cache=True)
def _null_vector_and_inverse(J: np.ndarray, B: np.ndarray):
    """(z, z# = zᵀB/Λ, Λ = zᵀ B z, full rank) at one point (`nullspace.
    nullspace_inverse_and_inertia` for r = 1)."""
    z, full_rank = unit_cross_product(J)
    Bz = matvec(B, z)
    inertia = dot(Bz, z)
    return z, Bz / inertia, inertia, full_rank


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


@njit(cache=True)
def _r1_law(B, Cv, g, J, Jdot_v, B_points, J_points, factor, q, v, X_WEd, X_WE, v_d, a_d,
            q_d, estimator_state, tau_ext, K_q, D_q, tau_previous, constants):
    """One tick of `NullSpaceImpedanceLaw.evaluate` for r = 1 (module docstring).

    Arguments, in the law's units: the model terms at (q, v) (B, C q̇, g, J (m, n) and J̇ q̇
    linear first), B (2, n, n) and J (2, m, n) at the central difference's points
    q ± h v/|v| and its factor |v|/(2h), the state q, v, the desired and the model's pose of
    E as [R | p] (3, 4) [m], the desired velocity and acceleration (linear first, m), q_d,
    the estimator state, τ_ext (zeros when not read), the diagonals of K_q and D_q, the last
    command (NaN: none), and the law's constants (`kernel_constants`).

    Returns (ok, [τ before the limits; estimator rate; γ; e_t; e_v] (3n + 2m: one array,
    which numba returns for less than five), ν, σ, the avoidance's torque through the null
    space (max |B z Λ⁻¹ zᵀ τ_jl|, 0 where it does not act), and whether a limit on the
    command may act, so that `limit_command` must run).
    ok is False (and the rest undefined) where the law is not this kernel's: σ below the
    threshold, J without full rank at one of the three points, or B or J B⁻¹ Jᵀ not positive
    definite to working precision.
    """
    n, m = q.size, J.shape[0]
    D_v, K_v, K_I, K_gamma = constants[0, :m], constants[1, :m], constants[2, :n], constants[3, :n]
    limit_table = constants[4:11, :n]
    D_nu, estimator, threshold = constants[11, 0], int(constants[11, 1]), constants[11, 2]
    margin, stiffness = constants[11, 3], constants[11, 4]
    B_inverse, positive = spd_inverse(B)
    empty = np.empty(0)
    if not positive:
        return False, empty, 0.0, np.inf, 0.0, True
    Binv_Jt = matmul(B_inverse, J.T)
    inverse_inertia = matmul(J, Binv_Jt)
    sigma = np.inf
    if threshold > 0.0:
        sigma = np.sqrt(max(np.linalg.eigvalsh(inverse_inertia)[0], 0.0))
    if not sigma >= threshold:
        return False, empty, 0.0, sigma, 0.0, True
    task_inertia, positive = spd_inverse(inverse_inertia)
    z, z_sharp, inertia, full_rank = _null_vector_and_inverse(J, B)
    _, z_sharp_plus, _, plus_rank = _null_vector_and_inverse(J_points[0], B_points[0])
    _, z_sharp_minus, _, minus_rank = _null_vector_and_inverse(J_points[1], B_points[1])
    if not (positive and full_rank and plus_rank and minus_rank):
        return False, empty, 0.0, sigma, 0.0, True
    # Element by element into a few arrays, in the numpy law's order of operations: numba
    # allocates every temporary array on the heap, which here cost as much as the arithmetic.
    z_sharp_dot, B_dot = np.empty(n), np.empty((n, n))
    for i in range(n):
        z_sharp_dot[i] = (z_sharp_plus[i] - z_sharp_minus[i]) * factor
        for j in range(n):
            B_dot[i, j] = (B_points[0, i, j] - B_points[1, i, j]) * factor
    nu = dot(z_sharp, v)

    # The outputs [τ before the limits; estimator rate; γ; e_t; e_v], filled in place.
    outputs = np.empty(3 * n + 2 * m)
    tau, rate, gamma = outputs[:n], outputs[n:2 * n], outputs[2 * n:3 * n]
    e_t, e_v = outputs[3 * n:3 * n + m], outputs[3 * n + m:]
    for i in range(3):
        e_t[i] = X_WEd[i, 3] - X_WE[i, 3]
    if m == 6:
        e_t[3:] = orientation_error(X_WEd[:, :3], X_WE[:, :3])
    if estimator == 0:
        B_v = matvec(B, v)
        for i in range(n):
            gamma[i] = estimator_state[i] + K_I[i] * B_v[i]
    elif estimator == 3:
        gamma[:] = 0.0
    else:
        gamma[:] = estimator_state
    J_sharp = matmul(Binv_Jt, task_inertia)
    J_v, J_Binv_gamma = matvec(J, v), matvec(J, matvec(B_inverse, gamma))
    u_v_minus_bias = np.empty(m)  # u_v − J̇ q̇
    for i in range(m):
        e_v[i] = v_d[i] - J_v[i]
        u_v = a_d[i] + D_v[i] * e_v[i] + K_v[i] * e_t[i] - J_Binv_gamma[i]
        u_v_minus_bias[i] = u_v - Jdot_v[i]

    # μ_ν = zᵀ C z − Λ_ν ż# z with zᵀ C z = ½ zᵀ Ḃ z (nullspace.nullspace_coriolis).
    mu_nu = 0.5 * dot(z, matvec(B_dot, z)) - inertia * dot(z_sharp_dot, z)
    e_nu = -nu
    posture = np.empty(n)
    for i in range(n):
        posture[i] = K_q[i] * (q_d[i] - q[i]) - D_q[i] * v[i]
    through = 0.0  # the avoidance's share of the null-space torque (limits.avoidance_torque)
    near_limit = False
    if margin >= 0.0:
        for i in range(n):
            if q[i] < limit_table[0, i] or q[i] > limit_table[1, i]:
                near_limit = True
                break
    if near_limit:
        tau_jl = stiffness * (np.maximum(0.0, margin - (q - limit_table[2]))
                              - np.maximum(0.0, margin - (limit_table[3] - q)))
        posture = posture + tau_jl
        through = np.max(np.abs(matvec(B, z * (dot(z, tau_jl) / inertia))))
    impedance = mu_nu * e_nu + D_nu * e_nu + dot(z, posture)
    u_nu = impedance / inertia

    null_rate = u_nu - dot(z_sharp_dot, v)
    u_q = matvec(J_sharp, u_v_minus_bias)
    for i in range(n):
        u_q[i] = u_q[i] + z[i] * null_rate
    B_u_q = matvec(B, u_q)
    cross_term = matvec(B_inverse, transposed_matvec(J, e_v))
    B_dot_v = matvec(B_dot, v) if estimator == 0 else B_u_q
    for i in range(n):
        tau[i] = B_u_q[i] + Cv[i] + g[i]
        cross = cross_term[i] / K_gamma[i]
        if estimator == 0:
            rate[i] = -K_I[i] * (gamma[i] + B_u_q[i] + B_dot_v[i]) - cross
        elif estimator == 1:
            rate[i] = -K_I[i] * (gamma[i] + tau_ext[i]) - cross
        elif estimator == 2:
            rate[i] = -K_I[i] * gamma[i] + tau_ext[i] + cross
        else:
            rate[i] = 0.0
    # The tests of limits.limit_command, each with its own comparison (NaN compares false).
    may_limit = False
    for i in range(n):
        if (abs(v[i]) > limit_table[4, i] or abs(tau[i]) > limit_table[5, i]
                or abs(tau[i] - tau_previous[i]) > limit_table[6, i]):
            may_limit = True
            break
    return True, outputs, nu, sigma, through, may_limit


@njit(_SIGNATURE, cache=True)
def r1_law_kernel(B, Cv, g, J, Jdot_v, B_points, J_points, factor, q, v, X_WEd, X_WE, v_d, a_d,
                  q_d, estimator_state, tau_ext, K_q, D_q, tau_previous, constants):
    """One tick of the law from the model's terms (`_r1_law`)."""
    return _r1_law(B, Cv, g, J, Jdot_v, B_points, J_points, factor, q, v, X_WEd, X_WE, v_d, a_d,
                   q_d, estimator_state, tau_ext, K_q, D_q, tau_previous, constants)


@njit(_TREE_SIGNATURE, cache=True)
def r1_law_kernel_on_tree(table, derivative_step, q, v, X_WEd, v_d, a_d, q_d, estimator_state,
                          tau_ext, K_q, D_q, tau_previous, constants):
    """One tick of the law with the model's terms from `rigid_body_kernel` on `table`.

    The model's terms at (q, v) and B and J at the central difference's points
    q ± h v/|v| (h = `derivative_step` [rad]; both q at rest, as in the numpy law) come
    from the table in the same call. The other arguments and the returns are `_r1_law`'s,
    followed by the model's X_WE as [R | p] (3, 4) [m].
    """
    n, m = q.size, v_d.size
    B, Cv, g, J, Jdot_v, X_WE = terms_at(table, q, v)
    B_points, J_points = np.empty((2, n, n)), np.empty((2, 6, n))
    speed = np.sqrt(dot(v, v))
    factor = 0.0
    if speed == 0.0:
        B_points[0], B_points[1] = B, B
        J_points[0], J_points[1] = J, J
    else:
        factor = speed / (2.0 * derivative_step)
        point, unused, X_unused = np.empty(n), np.empty(6), np.empty((3, 4))
        for side, sign in enumerate((1.0, -1.0)):
            for i in range(n):
                point[i] = q[i] + sign * (derivative_step * (v[i] / speed))
            fill_terms(table, point, point, False, B_points[side], unused, unused, J_points[side],
                       unused, X_unused)
    ok, outputs, nu, sigma, through, may_limit = _r1_law(
        B, Cv, g, J[:m], Jdot_v[:m], B_points, J_points[:, :m], factor, q, v, X_WEd, X_WE, v_d, a_d,
        q_d, estimator_state, tau_ext, K_q, D_q, tau_previous, constants)
    return ok, outputs, nu, sigma, through, may_limit, X_WE
