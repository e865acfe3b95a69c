"""How close the task is to a singular configuration, and the damping that keeps the law bounded.

Measure. σ = σ_min(J B^-1/2), the smallest singular value of the mass-weighted task
Jacobian. Its square is the smallest eigenvalue of Λ⁻¹ = J B⁻¹ Jᵀ, the inverse task-space
inertia that the dynamically consistent inverse inverts, so σ is what decides how large
J# = B⁻¹ Jᵀ Λ gets: ‖B^1/2 J#‖ = 1/σ. It costs one m×m symmetric eigenvalue problem.
(J B^-1/2 mixes units, m/(rad √(kg m²)) for the position rows and 1/√(kg m²) for the
orientation rows, as Λ does; the threshold below is a number in those units.)

Damping. Below a threshold σ₀ the inverse is damped (`nullspace.dynamically_consistent_inverse`
with `damping_sq`),

    J#_λ = B⁻¹ Jᵀ (J B⁻¹ Jᵀ + λ² I)⁻¹,   λ²(σ) = λ_max² exp(−x² / (1 − x²)),  x = σ/σ₀ < 1,

and λ = 0 for σ ≥ σ₀. The schedule is C^∞ (every derivative vanishes at σ₀, so the law
has no kink where the damping starts), equals λ_max² at σ = 0, and is below 1e-16 λ_max²
for x > 0.986: above the threshold the law is exactly the undamped one. Along each
mass-weighted singular direction with singular value s the inverse's gain is
s/(s² + λ²) ≤ 1/(2λ), so the torque stays bounded as s → 0, where the undamped 1/s is not.

Lost motion. Where the inverse is damped the task no longer controls the joint motion along
its weak directions (the elbow's stretch, as q4 → 0), and the null-space basis covers only
part of the null space that grows there. Left alone that motion coasts, through the
singularity and onto the other branch of the arm. The law damps it, in mass-weighted
velocities w = Lᵀ q̇ (B = L Lᵀ, Cholesky): with Ĵ = J L⁻ᵀ, its damped null-space projector
N̂ = I − Ĵᵀ (Ĵ Ĵᵀ + λ² I)⁻¹ Ĵ and ẑ = Lᵀ Z,

    G = N̂ − N̂ ẑ (ẑᵀ N̂ ẑ)⁻¹ ẑᵀ N̂,   τ_lost = −d L G Lᵀ q̇,

so that ẇ = −d G w: G is symmetric with eigenvalues in [0, 1], so τ_lost only removes energy
and damps each mode at a rate of at most d; G ẑ = 0, so Zᵀ τ_lost = 0 and the null-space
impedance does not feel it; and above the threshold N̂ is the projector onto span(ẑ), so
G = 0 (the law does not add it there at all).
"""

# No `from __future__ import annotations`: yaml_load_typed reads real annotation types.
from dataclasses import dataclass

import numpy as np

from nsimp_drake.validation import check_number, field_path

__all__ = ["SingularityDamping", "damping_squared", "lost_motion_damping_torque",
           "nullspace_basis_at", "task_conditioning"]


@dataclass
class SingularityDamping:
    """Where the damped inverse takes over, and how much it damps (module docstring)."""

    # σ₀: the damping acts where σ_min(J B^-1/2) is below this [units of J B^-1/2, see the
    # module docstring]; 0 turns it off (the undamped law everywhere). On the project's
    # 7-joint arms a comfortable posture has σ ≈ 0.2-0.3, and an elbow 0.2 rad from straight
    # about 0.05 (docs/derivation.md gives the figures).
    threshold: float = 0.1
    # λ_max, the damping at σ = 0 [same units]; it bounds the inverse's gain by 1/(2 λ).
    max_damping: float = 0.1
    # d, the rate [1/s] at which the law damps the joint motion that neither the damped task
    # nor the null-space basis controls (`lost_motion_damping_torque`), >= 0. Without it the
    # elbow coasts through a stretched singularity.
    lost_motion_damping: float = 30.0

    def validate(self, path: str = "controller.singularity") -> None:
        """Raises FieldError naming the field unless both are finite and >= 0 (λ_max > 0 when
        the damping is on)."""
        threshold = check_number(field_path(path, "threshold"), self.threshold, 0.0)
        check_number(field_path(path, "max_damping"), self.max_damping, 0.0,
                     low_open=threshold > 0.0)
        check_number(field_path(path, "lost_motion_damping"), self.lost_motion_damping, 0.0,
                     unit="1/s")


def task_conditioning(J: np.ndarray, B_inverse: np.ndarray) -> np.ndarray:
    """σ_min(J B^-1/2) = sqrt(λ_min(J B⁻¹ Jᵀ)) for J (..., m, n) and B⁻¹ (..., n, n); shape (...)."""
    if J.ndim == 2:  # one state: ndarray.dot has less overhead than @ on arrays this small
        inverse_inertia = J.dot(B_inverse.dot(J.T))
    else:
        inverse_inertia = J @ B_inverse @ np.swapaxes(J, -1, -2)
    smallest = np.linalg.eigvalsh(inverse_inertia)[..., 0]
    return np.sqrt(np.maximum(smallest, 0.0))


def damping_squared(sigma, config: SingularityDamping) -> np.ndarray:
    """λ²(σ) of the module docstring, elementwise for σ (...) [units of J B^-1/2, squared]."""
    sigma = np.asarray(sigma, float)
    if config.threshold <= 0.0:
        return np.zeros_like(sigma)
    x = np.minimum(sigma / config.threshold, 1.0)
    inside = x < 1.0
    exponent = np.where(inside, x * x / np.where(inside, 1.0 - x * x, 1.0), np.inf)
    return config.max_damping**2 * np.exp(-exponent)


def lost_motion_damping_torque(J: np.ndarray, B: np.ndarray, Z: np.ndarray, damping_sq: float,
                               rate: float, v: np.ndarray) -> np.ndarray:
    """τ_lost = −d L G Lᵀ q̇ [N m] (module docstring), for J (m, n), B [kg m²], the basis Z (n, r)
    at the same state, λ², d = `rate` [1/s] and q̇ = v [rad/s]."""
    m, n = J.shape
    L = np.linalg.cholesky(B)
    J_w = np.linalg.solve(L, J.T).T  # Ĵ = J L⁻ᵀ
    projector = np.eye(n) - J_w.T.dot(np.linalg.solve(J_w.dot(J_w.T) + damping_sq * np.eye(m), J_w))
    projected = projector.dot(L.T.dot(Z))  # N̂ ẑ
    lost = projector - projected.dot(np.linalg.solve(Z.T.dot(L).dot(projected), projected.T))
    return -rate * L.dot(lost.dot(L.T.dot(v)))


def nullspace_basis_at(basis, J: np.ndarray, B: np.ndarray,
                       config: SingularityDamping | None = None) -> np.ndarray:
    """Z (n, r) at one state as the law has it: `basis(J)` above the threshold, the damped
    basis `basis.damped(J, λ²)` below it (so that it stays defined where J loses rank).

    `basis` is a `nullspace.NullSpaceBasis`, B [kg m²] the mass matrix there; `config` the
    damping (the default one if None). For a batch, J (k, m, n) and B (k, n, n) give Z (k, n, r).
    """
    config = SingularityDamping() if config is None else config
    damping_sq = damping_squared(task_conditioning(J, np.linalg.inv(B)), config)
    if J.ndim == 2:
        return basis(J) if damping_sq == 0.0 else basis.damped(J, float(damping_sq))
    Z = np.empty((len(J), basis.n, basis.r))
    clear = damping_sq == 0.0
    if clear.any():
        Z[clear] = basis(J[clear])
    for k in np.flatnonzero(~clear):  # the few states near a singularity, one by one
        Z[k] = basis.damped(J[k], float(damping_sq[k]))
    return Z
