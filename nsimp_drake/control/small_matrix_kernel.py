"""Small dense linear algebra in plain loops, compiled with numba, for the compiled kernels.

On the sizes of an arm's model (7 × 7 and less) these loops take a fraction of the time of
numba's BLAS and LAPACK calls, and sum their products in a fixed order. `law_kernel` and
`differential_ik_kernel` share them. `unit_cross_product` and `orientation_error` are the
compiled forms of `nullspace.generalized_cross_product` (normalized) and
`orientation.orientation_error`; their docstrings say how.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["dot", "matmul", "matvec", "orientation_error", "spd_inverse", "transposed_matvec",
           "unit_cross_product"]


@njit(cache=True)
def matvec(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """A x by plain loops: on these sizes (7 × 7 and less) a third of the time numba's BLAS
    call takes, with the same products summed in order."""
    rows, columns = A.shape
    out = np.empty(rows)
    for i in range(rows):
        total = 0.0
        for j in range(columns):
            total += A[i, j] * x[j]
        out[i] = total
    return out


@njit(cache=True)
def dot(x: np.ndarray, y: np.ndarray) -> float:
    """x · y by a plain loop."""
    total = 0.0
    for i in range(x.size):
        total += x[i] * y[i]
    return total


@njit(cache=True)
def transposed_matvec(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Aᵀ x by plain loops."""
    rows, columns = A.shape
    out = np.zeros(columns)
    for i in range(rows):
        for j in range(columns):
            out[j] += A[i, j] * x[i]
    return out


@njit(cache=True)
def matmul(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """A B by plain loops."""
    rows, inner = A.shape
    columns = B.shape[1]
    out = np.zeros((rows, columns))
    for i in range(rows):
        for k in range(inner):
            a = A[i, k]
            for j in range(columns):
                out[i, j] += a * B[k, j]
    return out


@njit(cache=True)
def spd_inverse(S: np.ndarray) -> tuple[np.ndarray, bool]:
    """(S⁻¹, True) for a symmetric positive-definite S, by its Cholesky factor L
    (S⁻¹ = L⁻ᵀ L⁻¹, symmetric by construction); (anything, False) where S is not
    positive definite to working precision. B and J B⁻¹ Jᵀ are both SPD where the kernel
    applies; np.linalg.inv (LU) gives the same inverse to rounding."""
    size = S.shape[0]
    L = np.zeros((size, size))
    for j in range(size):
        diagonal = S[j, j]
        for k in range(j):
            diagonal -= L[j, k] * L[j, k]
        if not diagonal > 0.0:
            return L, False
        L[j, j] = np.sqrt(diagonal)
        for i in range(j + 1, size):
            total = S[i, j]
            for k in range(j):
                total -= L[i, k] * L[j, k]
            L[i, j] = total / L[j, j]
    L_inverse = np.zeros((size, size))
    for i in range(size):
        L_inverse[i, i] = 1.0 / L[i, i]
        for j in range(i):
            total = 0.0
            for k in range(j, i):
                total -= L[i, k] * L_inverse[k, j]
            L_inverse[i, j] = total / L[i, i]
    inverse = np.empty((size, size))
    for i in range(size):
        for j in range(i, size):
            total = 0.0
            for k in range(j, size):
                total += L_inverse[k, i] * L_inverse[k, j]
            inverse[i, j] = total
            inverse[j, i] = total
    return inverse, True


@njit(cache=True)
def unit_cross_product(J: np.ndarray) -> tuple[np.ndarray, bool]:
    """z/|z| for the generalized cross product z of J (n−1, n) (`nullspace.
    generalized_cross_product`), and False where J has lost rank (|z| ≤ 1e-12 of Hadamard's
    bound).

    By a Householder QR of Jᵀ = Q R (n−1 reflections) rather than n determinants: q, the
    last column of Q, spans null(J), and det([J; qᵀ]) = (−1)^(n−1) Π R_kk. Expanding that
    determinant along its last row gives (−1)^(n−1) q·z, so q·z = Π R_kk: z/|z| is q times
    the sign of Π R_kk, and |z| = |Π R_kk|.
    """
    m, n = J.shape
    A = np.empty((n, m))
    for i in range(m):
        for j in range(n):
            A[j, i] = J[i, j]
    reflectors = np.zeros((n, m))
    scales = np.zeros(m)
    product = 1.0
    for k in range(m):
        norm = 0.0
        for i in range(k, n):
            norm += A[i, k] * A[i, k]
        norm = np.sqrt(norm)
        if norm == 0.0:
            return np.zeros(n), False
        diagonal = -norm if A[k, k] >= 0.0 else norm  # R_kk, of the sign that avoids cancellation
        for i in range(k, n):
            reflectors[i, k] = A[i, k]
        reflectors[k, k] -= diagonal
        length_sq = 0.0
        for i in range(k, n):
            length_sq += reflectors[i, k] * reflectors[i, k]
        scales[k] = 2.0 / length_sq
        for j in range(k + 1, m):
            projection = 0.0
            for i in range(k, n):
                projection += reflectors[i, k] * A[i, j]
            projection *= scales[k]
            for i in range(k, n):
                A[i, j] -= projection * reflectors[i, k]
        product *= diagonal
    q = np.zeros(n)
    q[n - 1] = 1.0
    for k in range(m - 1, -1, -1):  # q = H_1 ⋯ H_(n−1) e_n
        projection = 0.0
        for i in range(k, n):
            projection += reflectors[i, k] * q[i]
        projection *= scales[k]
        for i in range(k, n):
            q[i] -= projection * reflectors[i, k]
    bound = 1.0
    for row in range(m):
        squared = 0.0
        for j in range(n):
            squared += J[row, j] * J[row, j]
        bound *= np.sqrt(squared)
    if product < 0.0:
        for i in range(n):
            q[i] = -q[i]
    return q, abs(product) > 1e-12 * bound


@njit(cache=True)
def orientation_error(R_WEd: np.ndarray, R_WE: np.ndarray) -> np.ndarray:
    """e_o = 2 ε of R_d R_eᵀ's unit quaternion (η, ε) with η ≥ 0 (`orientation.
    orientation_error`), by the branch on the largest of the trace and the diagonal that
    Drake's RotationMatrix::ToQuaternion takes."""
    M = matmul(R_WEd, R_WE.T)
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
