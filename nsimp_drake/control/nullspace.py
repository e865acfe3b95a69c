"""Null-space machinery for an n-joint arm with an m-dimensional task, r = n − m.

Conventions: `J` is (m, n) with full row rank m, `B` is the (n, n) mass matrix.

The basis `Z(q)` (n, r) spans the null space of `J`:

- r = 1: the generalized cross product of the rows of J, `z_i = (−1)^i det(J without
  column i)`, divided by its norm. It is polynomial in J before the normalization,
  so it never flips sign along a motion, and it vanishes only where J loses rank.
  (The partition `Z = [−J_a⁻¹ J_b; I]` of the seed is singular wherever the first m
  columns are, e.g. on the reference 7-joint arm whenever q2 = 0, where axes 1 and 3 line up.)
- r > 1: no basis is smooth and full rank on every configuration, so we anchor one.
  Given an orthonormal reference basis `Z_ref` (n, r), `Z = N Z_ref (Z_refᵀ N Z_ref)^(-1/2)`
  with the orthogonal projector `N = I − J⁺ J`. This is the orthonormal basis of
  null(J) closest to `Z_ref`; it is smooth, and full rank as long as null(J) has no
  direction orthogonal to span(Z_ref) (checked: an error says so otherwise).
  The anchor is the null space at a reference configuration.

Both vanish or jump where J loses rank. Near such configurations the law uses
`NullSpaceBasis.damped` instead: the same construction, `Z = Y (Yᵀ Y)^(-1/2)` with
`Y = N_λ A`, on the damped projector `N_λ = I − Jᵀ (J Jᵀ + λ² I)⁻¹ J`, which is smooth in q
for λ > 0 (its eigenvalue on a row-space direction of singular value s is λ²/(s² + λ²), 1 on
null(J)). With λ = 0 it is the orthogonal projector, and Z is the basis above (the cross
product's line for r = 1, the closest basis to the anchor for r > 1). As J loses rank the
damped null space grows smoothly into the directions J no longer moves, and Z turns
within it toward the anchor A instead of vanishing. For r = 1 the anchor is the reference
basis (the null space at the start posture), or, if there is none or N_λ maps it to almost
nothing, the joint axis that N_λ keeps longest; the sign follows the cross product where it
is nonzero.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable

import numpy as np


@functools.cache
def _minor_columns(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Row i: the columns 0..n−1 without i, (n, n−1); and the signs (−1)^i, (n,)."""
    columns = np.array([[j for j in range(n) if j != i] for i in range(n)], dtype=np.intp)
    return columns, (-1.0) ** np.arange(n)


def generalized_cross_product(J: np.ndarray) -> np.ndarray:
    """The n-vector of signed maximal minors of an (n−1, n) matrix; J z = 0 and |z| = volume.

    Also for a stack (..., n−1, n) of matrices, giving (..., n): one batched det call.
    """
    *_, m, n = J.shape
    if n != m + 1:
        raise ValueError(f"generalized_cross_product needs an (n-1, n) matrix, got {J.shape}")
    # Expanding det([xᵀ; J]) along its first row shows J z = 0 for these minors.
    columns, signs = _minor_columns(n)
    minors = np.swapaxes(J[..., columns], -3, -2)  # (..., i, rows of J, columns without i)
    return signs * np.linalg.det(minors)


class NullSpaceBasis:
    """A smooth null-space basis Z(J) (see the module docstring for the choice).

    Args:
      n: number of joints.
      m: task dimension (6 full pose, 3 position only), m < n.
      reference_basis: the (n, r) anchor Z_ref (orthonormalized here): required for
        r = n − m > 1; optional for r = 1, where only the damped basis uses it.
      min_singular_value: for r > 1, the smallest allowed singular value of Z_refᵀ N Z_ref
        (the cosine of the largest angle between null(J) and the anchor) before the basis is
        declared degenerate. Singular values move continuously, so a motion sampled finely
        enough (a change of less than this per sample) meets the bound before it can cross
        the surface where the basis would flip.
    """

    def __init__(self, n: int, m: int, reference_basis: np.ndarray | None = None,
                 min_singular_value: float = 1e-3):
        if not 0 < m < n:
            raise ValueError(f"task dimension m must satisfy 0 < m < n = {n}, got m = {m}")
        self.n, self.m, self.r = n, m, n - m
        self.min_singular_value = min_singular_value
        self._reference = None
        if self.r > 1 and reference_basis is None:
            raise ValueError(f"r = {self.r} > 1 needs a reference_basis of shape ({n}, {self.r})")
        if reference_basis is not None:
            reference_basis = np.asarray(reference_basis, float)
            if reference_basis.shape != (n, self.r):
                raise ValueError(
                    f"reference_basis must have shape ({n}, {self.r}), got {reference_basis.shape}"
                )
            self._reference, _ = np.linalg.qr(reference_basis)

    @classmethod
    def anchored_at(cls, J_reference: np.ndarray) -> "NullSpaceBasis":
        """A basis anchored at the null space of `J_reference` (m, n), via its SVD."""
        m, n = J_reference.shape
        _, _, Vt = np.linalg.svd(J_reference)
        return cls(n, m, reference_basis=Vt[m:].T)

    @property
    def reference_basis(self) -> np.ndarray | None:
        """The orthonormal anchor Z_ref (n, r); None for r = 1 without one."""
        return self._reference

    def __call__(self, J: np.ndarray) -> np.ndarray:
        """Z (n, r) with J Z = 0 and orthonormal columns; for a stack J (..., m, n), (..., n, r)."""
        if J.shape[-2:] != (self.m, self.n):
            raise ValueError(f"J must have shape ({self.m}, {self.n}), got {J.shape}")
        if self.r == 1:
            z = generalized_cross_product(J)
            norm = np.sqrt((z * z).sum(axis=-1))
            scale = np.prod(np.sqrt((J * J).sum(axis=-1)), axis=-1)  # Hadamard's bound on |z|
            if not (norm > 1e-12 * scale).all():
                raise np.linalg.LinAlgError("J has lost rank: the null space is not one-dimensional")
            return (z / norm[..., None])[..., None]
        projected = (np.eye(self.n) - np.linalg.pinv(J) @ J) @ self._reference  # N Z_ref
        overlap = self._reference.T @ projected
        # overlap = Z_refᵀ N Z_ref is symmetric positive semi-definite: its eigenvalues are its
        # singular values, so one eigh gives both the check and the inverse square root.
        eigenvalues, eigenvectors = np.linalg.eigh(overlap)
        smallest = float(np.min(eigenvalues[..., 0]))
        if not smallest >= self.min_singular_value:
            raise np.linalg.LinAlgError(
                f"null(J) has become orthogonal to the anchor basis (singular value {smallest:.2e}); "
                "re-anchor the NullSpaceBasis nearer this configuration"
            )
        return projected @ _inverse_sqrt(eigenvalues, eigenvectors)

    def damped(self, J: np.ndarray, damping_sq) -> np.ndarray:
        """The damped basis of the module docstring: Z (n, r) for J (m, n) and λ².

        Also for a stack J (k, m, n) with λ² (k,) of nearby configurations (the points of a
        central difference): the first one chooses the anchor and the sign, and the others
        share that anchor and are aligned with it, so that their differences are those of
        one smooth function. For r > 1 it raises LinAlgError where the anchor is too far,
        as `__call__` does.
        """
        single = J.ndim == 2
        Js = J[None] if single else J
        if Js.shape[-2:] != (self.m, self.n):
            raise ValueError(f"J must have shape ({self.m}, {self.n}), got {J.shape}")
        damping_sq = np.broadcast_to(np.asarray(damping_sq, float), Js.shape[:1])
        Jt = np.swapaxes(Js, -1, -2)
        damped_JJt = Js @ Jt + damping_sq[:, None, None] * np.eye(self.m)
        projectors = np.eye(self.n) - Jt @ np.linalg.solve(damped_JJt, Js)
        projected = projectors @ self._damped_anchor(projectors[0])
        eigenvalues, eigenvectors = np.linalg.eigh(np.swapaxes(projected, -1, -2) @ projected)
        if self.r > 1 and not float(np.min(eigenvalues[..., 0])) >= self.min_singular_value:
            raise np.linalg.LinAlgError(
                f"the damped null space has become orthogonal to the anchor basis (singular value "
                f"{float(np.min(eigenvalues[..., 0])):.2e}); re-anchor the NullSpaceBasis nearer "
                "this configuration")
        Zs = projected @ _inverse_sqrt(eigenvalues, eigenvectors)
        if self.r == 1:
            z = Zs[:, :, 0]
            signs = np.where(z @ z[0] < 0.0, -1.0, 1.0)  # the others aligned with the first
            if generalized_cross_product(Js[0]) @ z[0] < 0.0:
                signs = -signs
            Zs = Zs * signs[:, None, None]
        return Zs[0] if single else Zs

    def _damped_anchor(self, projector: np.ndarray) -> np.ndarray:
        """The anchor A (n, r) of the damped basis at a configuration with this N_λ."""
        if self.r > 1:
            return self._reference
        if self._reference is not None:
            overlap = float(np.sum((projector @ self._reference) ** 2))
            if overlap >= self.min_singular_value:
                return self._reference
        kept = (projector * projector).sum(axis=0)  # ‖N_λ e_k‖² per joint axis k
        return np.eye(self.n)[:, [int(np.argmax(kept))]]


def _inverse_sqrt(eigenvalues: np.ndarray, eigenvectors: np.ndarray) -> np.ndarray:
    """S^(-1/2) of a symmetric positive definite S (or a stack) from its eigenpairs."""
    return (eigenvectors * eigenvalues[..., None, :] ** -0.5) @ np.swapaxes(eigenvectors, -1, -2)


def dynamically_consistent_inverse(J: np.ndarray, B: np.ndarray,
                                   B_inverse: np.ndarray | None = None,
                                   damping_sq: float = 0.0) -> np.ndarray:
    """J# = B⁻¹ Jᵀ (J B⁻¹ Jᵀ + λ² I)⁻¹ (n, m); with λ² = `damping_sq` = 0 (the default) it is
    the inverse that makes Z# J# = 0 (see `control.singularity` for the damped one).

    `B_inverse`, if given, is B⁻¹ already computed (it saves a solve).
    """
    Binv_Jt = np.linalg.solve(B, J.T) if B_inverse is None else B_inverse.dot(J.T)
    inverse_inertia = J.dot(Binv_Jt)
    if damping_sq > 0.0:
        inverse_inertia = inverse_inertia + damping_sq * np.eye(J.shape[0])
    return Binv_Jt.dot(np.linalg.inv(inverse_inertia))


def nullspace_inverse_and_inertia(Z: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Z# = (Zᵀ B Z)⁻¹ Zᵀ B (r, n) and Λ_ν = Zᵀ B Z (r, r).

    Also for stacks Z (..., n, r) and B (..., n, n).
    """
    BZ = B @ Z
    BZ_t = np.swapaxes(BZ, -1, -2)
    Lambda = BZ_t @ Z  # = Zᵀ B Z, B symmetric
    if Z.shape[-1] == 1:
        return BZ_t / Lambda, Lambda
    return np.linalg.solve(Lambda, BZ_t), Lambda


def nullspace_inverse(Z: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Z# = (Zᵀ B Z)⁻¹ Zᵀ B (r, n), so that ν = Z# q̇ is the null-space velocity."""
    return nullspace_inverse_and_inertia(Z, B)[0]


def extended_jacobian(J: np.ndarray, Z_sharp: np.ndarray) -> np.ndarray:
    """J_E = [J; Z#] (n, n), mapping q̇ to ξ = [v; ν]."""
    return np.vstack((J, Z_sharp))


def extended_jacobian_inverse(J_sharp: np.ndarray, Z: np.ndarray) -> np.ndarray:
    """J_E⁻¹ = [J#  Z] (n, n); equal to inv(J_E) only with the dynamically consistent J#."""
    return np.hstack((J_sharp, Z))


def central_difference_points(q: np.ndarray, v: np.ndarray, step: float = 1e-5
                              ) -> tuple[tuple[np.ndarray, np.ndarray], float] | None:
    """The points (q + step v/|v|, q − step v/|v|) [rad] and the factor |v|/(2 step) of a rate
    along v.

    d/dt f(q + t v) at t = 0 is (f(points[0]) − f(points[1])) · factor, with a truncation
    error O(step²) relative, whatever the speed. None when v = 0 (the derivative is 0).
    """
    speed = math.sqrt(v.dot(v))  # = np.linalg.norm(v), with less overhead
    if speed == 0.0:
        return None
    offset = step * (v / speed)
    return (q + offset, q - offset), speed / (2.0 * step)


def derivative_along(
    function: Callable[[np.ndarray], np.ndarray], q: np.ndarray, v: np.ndarray, step: float = 1e-5
) -> np.ndarray:
    """d/dt function(q + t v) at t = 0, by a central difference of `step` [rad] along v.

    The step is taken along the unit direction v/|v| (`central_difference_points`).
    Returns zeros when v = 0.
    """
    difference = central_difference_points(q, v, step)
    if difference is None:
        return np.zeros_like(function(q))
    (plus, minus), factor = difference
    return (function(plus) - function(minus)) * factor


def nullspace_coriolis(Z: np.ndarray, Lambda: np.ndarray, Z_sharp_dot: np.ndarray,
                       B_dot: np.ndarray, CZ: np.ndarray | None = None) -> np.ndarray:
    """μ_ν = Zᵀ C Z − Λ_ν Ż# Z (r, r), C the Christoffel-form Coriolis matrix at (q, q̇).

    For r = 1 pass no `CZ`: zᵀ C z = ½ zᵀ Ḃ z exactly, since Ḃ − 2C is skew-symmetric.
    For r > 1 that gives only the symmetric part, so `CZ` = C(q, q̇) Z (n, r) is needed.
    """
    if CZ is None:
        if Z.shape[-1] != 1:
            raise ValueError("nullspace_coriolis needs C Z when r > 1")
        ZtCZ = 0.5 * Z.T.dot(B_dot.dot(Z))
    else:
        ZtCZ = Z.T.dot(CZ)
    return ZtCZ - Lambda.dot(Z_sharp_dot.dot(Z))
