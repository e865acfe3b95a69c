"""The model terms the control laws read, and the one place Drake's spatial order is converted.

The seed writes `B(q) q̈ + C(q, q̇) q̇ + g(q) = τ − τ_ext`. Its task vectors are linear
first, `[v; ω]`; Drake's spatial vectors are angular first, `[ω; v]`. `linear_first`
converts. `ArmModel` is what a law needs of an arm's model (`arms.ArmDynamics`
implements it with a MultibodyPlant), so that the math here depends on no Drake system.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from pydrake.math import RigidTransform

__all__ = ["ArmModel", "DynamicsTerms", "linear_first"]

_LINEAR_FIRST = np.array([3, 4, 5, 0, 1, 2])


def linear_first(angular_first: np.ndarray, axis: int = 0) -> np.ndarray:
    """Reorders the 6 entries along `axis` (the rows by default) of a Drake spatial vector/matrix
    [ω; v] into [v; ω]; e.g. axis=1 for a stack of Jacobians (k, 6, n)."""
    # One `take`: the same entries as concatenating the two halves, at a fraction of the
    # cost (this runs several times per control tick). The copy keeps the input's memory
    # order, as concatenation does (Drake returns Jacobians column-major), so that the
    # products computed from it round exactly as before.
    if angular_first.flags.f_contiguous and not angular_first.flags.c_contiguous:
        return angular_first.T.take(_LINEAR_FIRST, axis=angular_first.ndim - 1 - axis).T
    return angular_first.take(_LINEAR_FIRST, axis=axis)


@dataclass(frozen=True)
class DynamicsTerms:
    """Every model term the null-space impedance law needs at one state (q [rad], q̇ [rad/s]).

    Task vectors are linear first: `J q̇ = [ṗ_WE; ω_WE]` in W [m/s; rad/s].
    """

    B: np.ndarray  # mass matrix incl. reflected rotor inertia [kg m²], (n, n)
    Cv: np.ndarray  # C(q, q̇) q̇ [N m], (n,)
    g: np.ndarray  # gravity torques of the seed's model [N m], (n,)
    J: np.ndarray  # geometric Jacobian of E, linear rows first, (6, n)
    Jdot_v: np.ndarray  # J̇ q̇, linear first [m/s²; rad/s²], (6,)
    X_WE: RigidTransform  # pose of E in W


class ArmModel(Protocol):
    """The model of an n-joint arm that the control laws evaluate (SI units, linear first)."""

    n: int
    # Optional: the model as a table of `control.rigid_body_kernel`, or None; the law's
    # kernel then evaluates the model itself (a model without it is read through `terms`).
    tree: np.ndarray | None

    def terms(self, q: np.ndarray, v: np.ndarray) -> DynamicsTerms:
        """Every term at (q [rad], v [rad/s])."""

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """B(q) [kg m²], (n, n)."""

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """J(q) of E, linear rows first, (6, n)."""

    def coriolis_times(self, q: np.ndarray, v: np.ndarray, w: np.ndarray) -> np.ndarray:
        """C(q, v) w [N m] for w of shape (n,) or (n, k)."""

    def mass_matrices_and_jacobians(self, points) -> tuple[np.ndarray, np.ndarray]:
        """B(q) (k, n, n) and J(q) (k, 6, n) at each q of `points` ((k, n), or k configurations)."""
