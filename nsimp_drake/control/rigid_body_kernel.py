"""The model terms of a fixed-base arm of revolute joints, compiled with numba.

`arms.ArmDynamics` evaluates B, C q̇, g, J, J̇ q̇ and X_WE with a MultibodyPlant, and from
Python each of its calls costs 1–3 µs of binding overhead: the terms a tick of the law needs
(at q and at the central difference's two points) cost 25 µs that way, four times Drake's
whole C++ inverse-dynamics controller. This module evaluates the same terms in compiled
code, from a table of the plant's own parameters (`arms.tree_table`, read from the plant
and checked against it when built; tests/test_rigid_body_kernel.py pins the two).

The table is one array (count + 1, 31): a row per moving body, parents before children
(welded bodies merged into the body they are welded to), each body's frame being its
joint's child frame M, with the columns

- 0 the parent's row (−1: the world), 1 the joint's index in q and q̇;
- 2–10 R_PF (row by row) and 11–13 p_PF [m]: the pose of the joint's parent frame F in
  the parent's frame (in W for the world);
- 14–16 the joint's unit axis in F (and M): X_FM(q) rotates about it by q;
- 17 the mass [kg], 18–20 the centre of mass in M [m], 21–29 the rotational inertia about
  the centre of mass in M [kg m²] (row by row);
- 30 the reflected rotor inertia the joint adds to B's diagonal [kg m²];

and a last row [the row of E's body, R_BE (9), p_BE (3) [m], the gravity vector in W (3)
[m/s²]]. One array, because numba unboxes each argument of a call from Python.

The formulas (x the position in W, z_j the axis of joint j in W, A_k the joints from the
base to body k, each sum over the bodies k):
- B = Σ m_k Jv_kᵀ Jv_k + Jω_kᵀ I_k Jω_k (+ the rotor inertias), where Jv_k, the Jacobian
  of body k's centre of mass c_k, has the columns z_j × (c_k − x_j) for j in A_k, and
  Jω_k the columns z_j;
- g = −Σ m_k Jv_kᵀ g_W (the seed's sign: g = −τ_g);
- C q̇ = Σ Jv_kᵀ m_k a_k + Jω_kᵀ (I_k α_k + ω_k × I_k ω_k), with the accelerations at q̈ = 0
  from the forward recursion ω_k = ω_p + z_k q̇_k, α_k = α_p + ω_p × z_k q̇_k,
  a_o,k = a_o,p + α_p × r + ω_p × (ω_p × r) (r from the parent's origin to the joint's);
- J̇ q̇ of E is E's acceleration at q̈ = 0, and J's columns are [z_j × (x_E − x_j); z_j].
Task vectors are linear first, as in `control.model_terms`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import float64, njit, types

# The entry points called from Python take one signature each, in which every array may have
# any memory layout and be read-only (a context's values are): one compilation, made when the
# module is first imported and cached, covers every call, so that no run stops to compile.
# `law_kernel` and `differential_ik_kernel` use the same array types.
ANY_VECTOR, ANY_MATRIX, ANY_STACK = (types.Array(float64, dimensions, "A", readonly=True)
                                     for dimensions in (1, 2, 3))

__all__ = ["ANY_MATRIX", "ANY_STACK", "ANY_VECTOR", "TABLE_COLUMNS", "fill_terms",
           "mass_matrix_and_jacobian_at", "terms_at", "tree_mass_matrices_jacobians_and_poses",
           "tree_mass_matrix_and_jacobian", "tree_position_of_E", "tree_terms"]

TABLE_COLUMNS = 31


@njit(cache=True)
def _cross_into(out, a0, a1, a2, b0, b1, b2):
    out[0] = a1 * b2 - a2 * b1
    out[1] = a2 * b0 - a0 * b2
    out[2] = a0 * b1 - a1 * b0


@njit(cache=True)
def _kinematics(table, q):
    """Per body in W: rotation R (count, 3, 3), origin x, joint axis z, centre of mass c
    (count, 3) and rotational inertia about it I (count, 3, 3)."""
    count = table.shape[0] - 1
    # Two allocations, not five: each costs about as much as a body's arithmetic.
    matrices, vectors = np.empty((2 * count, 3, 3)), np.empty((3 * count, 3))
    R, I = matrices[:count], matrices[count:]
    x, z, c = vectors[:count], vectors[count:2 * count], vectors[2 * count:]
    for k in range(count):
        row = table[k]
        p = int(row[0])
        # R_WF = R_Wp R_PF and the joint's origin x = x_p + R_Wp p_PF.
        for i in range(3):
            if p < 0:
                for j in range(3):
                    R[k, i, j] = row[2 + 3 * i + j]
                x[k, i] = row[11 + i]
            else:
                for j in range(3):
                    R[k, i, j] = (R[p, i, 0] * row[2 + j] + R[p, i, 1] * row[5 + j]
                                  + R[p, i, 2] * row[8 + j])
                x[k, i] = (x[p, i] + R[p, i, 0] * row[11] + R[p, i, 1] * row[12]
                           + R[p, i, 2] * row[13])
        ax, ay, az = row[14], row[15], row[16]
        for i in range(3):
            z[k, i] = R[k, i, 0] * ax + R[k, i, 1] * ay + R[k, i, 2] * az
        # R_WM = R_WF R_FM(q), R_FM by Rodrigues' formula.
        cq, sq = math.cos(q[int(row[1])]), math.sin(q[int(row[1])])
        t = 1.0 - cq
        F00, F01, F02 = cq + ax * ax * t, ax * ay * t - az * sq, ax * az * t + ay * sq
        F10, F11, F12 = ay * ax * t + az * sq, cq + ay * ay * t, ay * az * t - ax * sq
        F20, F21, F22 = az * ax * t - ay * sq, az * ay * t + ax * sq, cq + az * az * t
        for i in range(3):
            r0, r1, r2 = R[k, i, 0], R[k, i, 1], R[k, i, 2]
            R[k, i, 0] = r0 * F00 + r1 * F10 + r2 * F20
            R[k, i, 1] = r0 * F01 + r1 * F11 + r2 * F21
            R[k, i, 2] = r0 * F02 + r1 * F12 + r2 * F22
        for i in range(3):
            c[k, i] = x[k, i] + R[k, i, 0] * row[18] + R[k, i, 1] * row[19] + R[k, i, 2] * row[20]
        # I_W = R I_M Rᵀ.
        for i in range(3):
            for j in range(3):
                total = 0.0
                for a in range(3):
                    RI = (R[k, i, 0] * row[21 + a] + R[k, i, 1] * row[24 + a]
                          + R[k, i, 2] * row[27 + a])
                    total += RI * R[k, j, a]
                I[k, i, j] = total
    return R, x, z, c, I


@njit(cache=True)
def _pose_of_E(table, R, x, X_WE):
    """Fills X_WE [R | p] (3, 4) [m] from the bodies' rotations R and origins x."""
    last = table[table.shape[0] - 1]
    body_E = int(last[0])
    for i in range(3):
        for j in range(3):
            X_WE[i, j] = (R[body_E, i, 0] * last[1 + j] + R[body_E, i, 1] * last[4 + j]
                          + R[body_E, i, 2] * last[7 + j])
        X_WE[i, 3] = (x[body_E, i] + R[body_E, i, 0] * last[10] + R[body_E, i, 1] * last[11]
                      + R[body_E, i, 2] * last[12])


@njit(cache=True)
def fill_terms(table, q, v, with_velocity, B, Cv, g, J, Jdot_v, X_WE):
    """Fills B, J and X_WE at q [rad], and with `with_velocity` also C q̇, g and J̇ q̇ at
    (q, v [rad/s]) (module docstring)."""
    count = table.shape[0] - 1
    n = q.size
    R, x, z, c, I = _kinematics(table, q)
    _pose_of_E(table, R, x, X_WE)
    last = table[count]
    body_E = int(last[0])

    # Every work vector is a row of one array (numba allocates each array on the heap, and
    # on these sizes the allocations cost as much as the arithmetic); ω, α and a start at 0.
    work = np.zeros((5 * count + 9, 3))
    omega, alpha, a = work[:count], work[count:2 * count], work[2 * count:3 * count]
    lever, I_z = work[3 * count:4 * count], work[4 * count:5 * count]
    base = 5 * count
    spin, w_s, r = work[base], work[base + 1], work[base + 2]
    t1, t2, d = work[base + 3], work[base + 4], work[base + 5]
    Iw, force, moment = work[base + 6], work[base + 7], work[base + 8]
    if with_velocity:
        # The forward recursion at q̈ = 0 (no gravity: that is g's).
        for k in range(count):
            p = int(table[k, 0])
            rate = v[int(table[k, 1])]
            for i in range(3):
                spin[i] = z[k, i] * rate
            if p < 0:
                omega[k] = spin
                continue
            for i in range(3):
                r[i] = x[k, i] - x[p, i]
                omega[k, i] = omega[p, i] + spin[i]
            _cross_into(w_s, omega[p, 0], omega[p, 1], omega[p, 2], spin[0], spin[1], spin[2])
            _cross_into(t1, alpha[p, 0], alpha[p, 1], alpha[p, 2], r[0], r[1], r[2])
            _cross_into(t2, omega[p, 0], omega[p, 1], omega[p, 2], r[0], r[1], r[2])
            _cross_into(r, omega[p, 0], omega[p, 1], omega[p, 2], t2[0], t2[1], t2[2])
            for i in range(3):
                alpha[k, i] = alpha[p, i] + w_s[i]
                a[k, i] = a[p, i] + t1[i] + r[i]
        for i in range(n):
            Cv[i] = 0.0
            g[i] = 0.0

    B[:, :] = 0.0
    chain = np.empty(count, np.int64)
    for k in range(count):
        mass = table[k, 17]
        length, j = 0, k
        while j >= 0:
            chain[length] = j
            _cross_into(lever[length], z[j, 0], z[j, 1], z[j, 2], c[k, 0] - x[j, 0],
                        c[k, 1] - x[j, 1], c[k, 2] - x[j, 2])
            for i in range(3):
                I_z[length, i] = I[k, i, 0] * z[j, 0] + I[k, i, 1] * z[j, 1] + I[k, i, 2] * z[j, 2]
            length += 1
            j = int(table[j, 0])
        for e in range(length):
            row = int(table[chain[e], 1])
            for f in range(e, length):
                jf = chain[f]
                value = (mass * (lever[e, 0] * lever[f, 0] + lever[e, 1] * lever[f, 1]
                                 + lever[e, 2] * lever[f, 2])
                         + I_z[e, 0] * z[jf, 0] + I_z[e, 1] * z[jf, 1] + I_z[e, 2] * z[jf, 2])
                column = int(table[jf, 1])
                B[row, column] += value
                if column != row:
                    B[column, row] += value
        if not with_velocity:
            continue
        # The force and moment that move body k as at q̈ = 0: m a_c and I α + ω × I ω.
        for i in range(3):
            d[i] = c[k, i] - x[k, i]
        _cross_into(t1, alpha[k, 0], alpha[k, 1], alpha[k, 2], d[0], d[1], d[2])
        _cross_into(t2, omega[k, 0], omega[k, 1], omega[k, 2], d[0], d[1], d[2])
        _cross_into(d, omega[k, 0], omega[k, 1], omega[k, 2], t2[0], t2[1], t2[2])
        for i in range(3):
            force[i] = mass * (a[k, i] + t1[i] + d[i])
            Iw[i] = I[k, i, 0] * omega[k, 0] + I[k, i, 1] * omega[k, 1] + I[k, i, 2] * omega[k, 2]
        _cross_into(t1, omega[k, 0], omega[k, 1], omega[k, 2], Iw[0], Iw[1], Iw[2])
        for i in range(3):
            moment[i] = (I[k, i, 0] * alpha[k, 0] + I[k, i, 1] * alpha[k, 1]
                         + I[k, i, 2] * alpha[k, 2] + t1[i])
        for e in range(length):
            jn = chain[e]
            row = int(table[jn, 1])
            Cv[row] += (lever[e, 0] * force[0] + lever[e, 1] * force[1] + lever[e, 2] * force[2]
                        + z[jn, 0] * moment[0] + z[jn, 1] * moment[1] + z[jn, 2] * moment[2])
            g[row] -= mass * (lever[e, 0] * last[13] + lever[e, 1] * last[14]
                              + lever[e, 2] * last[15])
    for k in range(count):
        row = int(table[k, 1])
        B[row, row] += table[k, 30]

    J[:, :] = 0.0
    j = body_E
    while j >= 0:
        column = int(table[j, 1])
        _cross_into(t1, z[j, 0], z[j, 1], z[j, 2], X_WE[0, 3] - x[j, 0], X_WE[1, 3] - x[j, 1],
                    X_WE[2, 3] - x[j, 2])
        for i in range(3):
            J[i, column], J[3 + i, column] = t1[i], z[j, i]
        j = int(table[j, 0])
    if with_velocity:
        for i in range(3):
            d[i] = X_WE[i, 3] - x[body_E, i]
        _cross_into(t1, alpha[body_E, 0], alpha[body_E, 1], alpha[body_E, 2], d[0], d[1], d[2])
        _cross_into(t2, omega[body_E, 0], omega[body_E, 1], omega[body_E, 2], d[0], d[1], d[2])
        _cross_into(d, omega[body_E, 0], omega[body_E, 1], omega[body_E, 2], t2[0], t2[1], t2[2])
        for i in range(3):
            Jdot_v[i] = a[body_E, i] + t1[i] + d[i]
            Jdot_v[3 + i] = alpha[body_E, i]


@njit(cache=True)
def terms_at(table, q, v):
    """(B, C q̇, g, J, J̇ q̇, X_WE) at (q [rad], v = q̇ [rad/s]), as `control.model_terms.
    DynamicsTerms` holds them (linear first; X_WE as [R | p] (3, 4) [m]). For compiled
    callers, which compile it for their own array types; from Python, `tree_terms`."""
    n = q.size
    B, Cv, g, J, Jdot_v, X_WE = (np.empty((n, n)), np.empty(n), np.empty(n), np.empty((6, n)),
                                 np.empty(6), np.empty((3, 4)))
    fill_terms(table, q, v, True, B, Cv, g, J, Jdot_v, X_WE)
    return B, Cv, g, J, Jdot_v, X_WE


@njit((ANY_MATRIX, ANY_MATRIX), cache=True)
def tree_mass_matrices_jacobians_and_poses(table, points):
    """`tree_mass_matrix_and_jacobian` at each row of `points` (k, n) [rad]: B (k, n, n),
    J (k, 6, n) and X_WE (k, 3, 4)."""
    k, n = points.shape
    B, J, X_WE, unused = np.empty((k, n, n)), np.empty((k, 6, n)), np.empty((k, 3, 4)), np.empty(6)
    for i in range(k):
        fill_terms(table, points[i], points[i], False, B[i], unused, unused, J[i], unused, X_WE[i])
    return B, J, X_WE


@njit((ANY_MATRIX, ANY_VECTOR), cache=True)
def tree_position_of_E(table, q):
    """p_WE (3,) [m] at q [rad]."""
    R, x, _, _, _ = _kinematics(table, q)
    X_WE = np.empty((3, 4))
    _pose_of_E(table, R, x, X_WE)
    return X_WE[:, 3].copy()


@njit(cache=True)
def mass_matrix_and_jacobian_at(table, q):
    """(B (n, n) [kg m²], J of E (6, n) linear first, X_WE as [R | p] (3, 4) [m]) at q [rad].
    For compiled callers; from Python, `tree_mass_matrix_and_jacobian`."""
    n = q.size
    B, J, X_WE, unused = np.empty((n, n)), np.empty((6, n)), np.empty((3, 4)), np.empty(6)
    fill_terms(table, q, q, False, B, unused, unused, J, unused, X_WE)
    return B, J, X_WE


@njit((ANY_MATRIX, ANY_VECTOR, ANY_VECTOR), cache=True)
def tree_terms(table, q, v):
    """`terms_at`, from Python."""
    return terms_at(table, q, v)


@njit((ANY_MATRIX, ANY_VECTOR), cache=True)
def tree_mass_matrix_and_jacobian(table, q):
    """`mass_matrix_and_jacobian_at`, from Python."""
    return mass_matrix_and_jacobian_at(table, q)
