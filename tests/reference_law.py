"""A frozen copy of the null-space impedance law as it was before it was made fast (issue 10).

`tests/test_law_equivalence.py` pins the library's `NullSpaceImpedanceLaw` to this one.
Everything the law computed with is copied here, as it was: the null-space basis, both
inverses, the central difference, the polarized C(q, q̇) Z. Only what the speed-up did not
touch comes from the library: the model's terms (`ArmModel.terms`, `mass_matrix`,
`jacobian`, `bias`), the gains, the orientation error and the result types. Do not edit
this file to follow the library; it is the yardstick.
"""

from __future__ import annotations

import numpy as np

from nsimp_drake.control.law import (
    ESTIMATORS_NEEDING_TAU_EXT,
    ControlStep,
    TaskReference,
)
from nsimp_drake.control.orientation import orientation_error


def generalized_cross_product(J: np.ndarray) -> np.ndarray:
    n = J.shape[1]
    return np.array([(-1.0) ** i * np.linalg.det(np.delete(J, i, axis=1)) for i in range(n)])


def _symmetric_inverse_sqrt(S: np.ndarray) -> np.ndarray:
    eigenvalues, eigenvectors = np.linalg.eigh(S)
    return eigenvectors @ np.diag(eigenvalues**-0.5) @ eigenvectors.T


class ReferenceBasis:
    """NullSpaceBasis as it was; `reference` is the orthonormal anchor (None for r = 1)."""

    def __init__(self, n: int, m: int, reference: np.ndarray | None,
                 min_singular_value: float = 1e-3):
        self.n, self.m, self.r = n, m, n - m
        self.min_singular_value = min_singular_value
        self._reference = reference

    def __call__(self, J: np.ndarray) -> np.ndarray:
        if self.r == 1:
            z = generalized_cross_product(J)
            norm = np.linalg.norm(z)
            scale = np.prod(np.linalg.norm(J, axis=1))
            if not norm > 1e-12 * scale:
                raise np.linalg.LinAlgError("J has lost rank: the null space is not one-dimensional")
            return (z / norm)[:, None]
        projector = np.eye(self.n) - np.linalg.pinv(J) @ J
        projected = projector @ self._reference
        overlap = self._reference.T @ projected
        smallest = np.linalg.svd(overlap, compute_uv=False)[-1]
        if smallest < self.min_singular_value:
            raise np.linalg.LinAlgError("null(J) has become orthogonal to the anchor basis")
        return projected @ _symmetric_inverse_sqrt(overlap)


def dynamically_consistent_inverse(J: np.ndarray, B: np.ndarray) -> np.ndarray:
    Binv_Jt = np.linalg.solve(B, J.T)
    return Binv_Jt @ np.linalg.inv(J @ Binv_Jt)


def nullspace_inverse(Z: np.ndarray, B: np.ndarray) -> np.ndarray:
    BZ = B @ Z
    return np.linalg.solve(Z.T @ BZ, BZ.T)


def derivative_along(function, q: np.ndarray, v: np.ndarray, step: float = 1e-5) -> np.ndarray:
    speed = float(np.linalg.norm(v))
    if speed == 0.0:
        return np.zeros_like(function(q))
    direction = v / speed
    return (function(q + step * direction) - function(q - step * direction)) * (speed / (2.0 * step))


def coriolis_times(dynamics, q: np.ndarray, v: np.ndarray, W: np.ndarray) -> np.ndarray:
    """C(q, v) W by polarization, one column at a time, as ArmDynamics did."""
    return np.column_stack([0.25 * (dynamics.bias(q, v + w) - dynamics.bias(q, v - w))
                            for w in W.T])


class ReferenceLaw:
    """`NullSpaceImpedanceLaw.evaluate` as it was, on the same model, gains and basis as `law`."""

    def __init__(self, law):
        self.dynamics = law.dynamics
        self.n, self.m, self.r = law.n, law.m, law.r
        self.gains = law.gains
        self.estimator = law.estimator
        self.derivative_step = law.derivative_step
        self.basis = ReferenceBasis(law.n, law.m, law.basis.reference_basis,
                                    law.basis.min_singular_value)

    def _Z_sharp_and_B(self, q: np.ndarray) -> np.ndarray:
        B = self.dynamics.mass_matrix(q)
        Z = self.basis(self.dynamics.jacobian(q)[: self.m])
        return np.vstack((nullspace_inverse(Z, B), B))

    def evaluate(self, q: np.ndarray, v: np.ndarray, reference: TaskReference,
                 estimator_state: np.ndarray, tau_ext_measured: np.ndarray | None = None,
                 K_q: np.ndarray | None = None, D_q: np.ndarray | None = None) -> ControlStep:
        m, k = self.m, self.gains
        K_q = k.K_q if K_q is None else K_q
        D_q = k.D_q if D_q is None else D_q
        # The only change: the library now also takes these as diagonals (the LeafSystem does).
        K_q, D_q = (np.diag(x) if np.ndim(x) == 1 else x for x in (K_q, D_q))
        terms = self.dynamics.terms(q, v)
        B, J, Jdot_v = terms.B, terms.J[:m], terms.Jdot_v[:m]

        e_t = reference.X_WEd.translation() - terms.X_WE.translation()
        if m == 6:
            e_t = np.concatenate((e_t, orientation_error(reference.X_WEd.rotation(),
                                                         terms.X_WE.rotation())))
        e_v = reference.V_WEd[:m] - J @ v

        Z = self.basis(J)
        Z_sharp = nullspace_inverse(Z, B)
        J_sharp = dynamically_consistent_inverse(J, B)
        rates = derivative_along(self._Z_sharp_and_B, q, v, self.derivative_step)
        Z_sharp_dot, B_dot = rates[: self.r], rates[self.r:]
        nu = Z_sharp @ v

        gamma = self._gamma(estimator_state, B, v)
        Binv = np.linalg.inv(B)
        u_v = reference.A_WEd[:m] + k.D_v @ e_v + k.K_v @ e_t - J @ Binv @ gamma

        Lambda_nu = Z.T @ B @ Z
        mu_nu = Z.T @ coriolis_times(self.dynamics, q, v, Z) - Lambda_nu @ Z_sharp_dot @ Z
        e_nu = -nu
        e_q = reference.q_d - q
        e_q_dot = -v
        u_nu = np.linalg.solve(
            Lambda_nu, mu_nu @ e_nu + k.D_nu @ e_nu + Z.T @ (K_q @ e_q + D_q @ e_q_dot)
        )

        u_q = J_sharp @ (u_v - Jdot_v) + Z @ (u_nu - Z_sharp_dot @ v)
        tau = B @ u_q + terms.Cv + terms.g

        cross_term = np.linalg.solve(k.K_gamma, Binv @ J.T @ e_v)
        if self.estimator in ESTIMATORS_NEEDING_TAU_EXT:
            if tau_ext_measured is None:
                raise ValueError(f"estimator {self.estimator!r} needs a measured tau_ext")
        if self.estimator == "momentum":
            Ct_v = B_dot @ v - terms.Cv
            rate = -k.K_I @ gamma - k.K_I @ (tau + Ct_v - terms.g) - cross_term
        elif self.estimator == "measured":
            rate = -k.K_I @ (gamma + tau_ext_measured) - cross_term
        elif self.estimator == "literal":
            rate = -k.K_I @ gamma + tau_ext_measured + cross_term
        else:
            rate = np.zeros(self.n)
        return ControlStep(tau=tau, gamma=gamma, e_t=e_t, e_v=e_v, nu=nu,
                           estimator_rate=rate, p_WE=terms.X_WE.translation())

    def _gamma(self, estimator_state: np.ndarray, B: np.ndarray, v: np.ndarray) -> np.ndarray:
        if self.estimator == "momentum":
            return estimator_state + self.gains.K_I @ B @ v
        if self.estimator == "off":
            return np.zeros(self.n)
        return np.asarray(estimator_state, float)
