"""Gains of the null-space impedance controller, defaulting to the seed article's table, and
the discrete-time stability check of them against the control period."""


from dataclasses import dataclass, field, fields

import numpy as np

from nsimp_drake.validation import FieldError, check_vector, field_path


def _diagonal(values: list[float]) -> list[float]:
    return field(default_factory=lambda: list(values))


@dataclass
class NullSpaceImpedanceGains:
    """Diagonal gain matrices, each given by its diagonal.

    A list of one value `[k]` means `k I` of whatever size the matrix has (the seed
    writes `D_λ = 5 I_5`, which for a 6-D task on 7 joints must read `5 I_r`, r = 1).
    Otherwise a list has exactly the matrix's size. Every entry must be finite and
    positive, which makes the matrix positive definite.
    """

    # Task position stiffness K_p [1/s² , i.e. (m/s²)/m], size 3.
    K_p: list[float] = _diagonal([500.0])
    # Task orientation stiffness K_o [1/s²], size 3; the Lyapunov proof needs it isotropic.
    K_o: list[float] = _diagonal([500.0])
    # Task linear damping, first half of D_v [1/s], size 3.
    D_p: list[float] = _diagonal([30.0])
    # Task angular damping, second half of D_v [1/s], size 3.
    D_o: list[float] = _diagonal([300.0])
    # Disturbance estimator rate K_I [1/s], size n.
    K_I: list[float] = _diagonal([150.0])
    # Disturbance estimator weight K_γ [(rad/s²)/(N m) · s, as in the seed's V₁], size n.
    K_gamma: list[float] = _diagonal([150.0])
    # Null-space joint stiffness K_q [N m/rad], size n.
    K_q: list[float] = _diagonal([40.0])
    # Null-space joint damping D_q [N m s/rad], size n.
    D_q: list[float] = _diagonal([10.0])
    # Null-space impedance damping D_ν [N m s/rad per unit ν], size r.
    D_nu: list[float] = _diagonal([5.0])

    def matrices(self, n: int, m: int, path: str = "controller.gains") -> "GainMatrices":
        """Validated diagonal matrices for n joints and an m-dimensional task (3 or 6).

        Raises FieldError naming `path.<gain>` for a gain of the wrong size or not positive.
        """
        if m not in (3, 6):
            raise FieldError("controller.task_dimension", "3 (position) or 6 (pose)", m)
        if not 0 < m < n:
            raise FieldError("controller.task_dimension", f"less than the arm's {n} joints", m)
        sizes = dict(K_p=3, K_o=3, D_p=3, D_o=3, K_I=n, K_gamma=n, K_q=n, D_q=n, D_nu=n - m)
        diagonals = {f.name: check_vector(field_path(path, f.name), getattr(self, f.name),
                                          sizes[f.name], 0.0, low_open=True, broadcast=True)
                     for f in fields(self)}
        K_v = np.concatenate((diagonals["K_p"], diagonals["K_o"]))[:m]
        D_v = np.concatenate((diagonals["D_p"], diagonals["D_o"]))[:m]
        return GainMatrices(
            K_v=np.diag(K_v), D_v=np.diag(D_v),
            K_I=np.diag(diagonals["K_I"]), K_gamma=np.diag(diagonals["K_gamma"]),
            K_q=np.diag(diagonals["K_q"]), D_q=np.diag(diagonals["D_q"]),
            D_nu=np.diag(diagonals["D_nu"]),
        )


@dataclass(frozen=True)
class GainMatrices:
    """The gains as matrices: K_v, D_v (m, m); K_I, K_γ, K_q, D_q (n, n); D_ν (r, r)."""

    K_v: np.ndarray
    D_v: np.ndarray
    K_I: np.ndarray
    K_gamma: np.ndarray
    K_q: np.ndarray
    D_q: np.ndarray
    D_nu: np.ndarray


def check_discrete_stability(gains: NullSpaceImpedanceGains, n: int, m: int, period_s: float,
                             estimator_integrates: bool = True,
                             path: str = "controller.gains") -> None:
    """Refuses gains that no closed loop sampled at `period_s` T [s] can keep stable.

    With the model exact, each task axis is ë + D ė + K e = 0, and the discrete plant steps
    it with the torque of x_k held over the step (semi-implicit Euler: v_(k+1) from x_k, then
    q_(k+1) = q_k + T v_(k+1)). Its poles solve z² − (2 − K T² − D T) z + (1 − D T) = 0, inside
    the unit circle iff D T < 2 and K T² + 2 D T < 4 (Jury). The estimator's error obeys
    e_(k+1) = (1 − K_I T) e_k (forward Euler of ė = −K_I e), stable iff K_I T < 2. These are
    necessary conditions: delay, noise and model error need margin beyond them.

    Raises FieldError naming the gain, with the bound and the products D T, K T², K_I T.
    """
    T = period_s
    matrices = gains.matrices(n, m, path)
    K, D = np.diag(matrices.K_v), np.diag(matrices.D_v)
    names = (("K_p", "D_p"), ("K_o", "D_o"))
    for axis in range(m):
        stiffness, damping = names[axis // 3]
        k, d = K[axis], D[axis]
        products = f"here D T = {d * T:.4g}, K T² = {k * T * T:.4g}"
        if d * T >= 2.0:
            raise FieldError(field_path(path, damping),
                             f"< 2/T = {2.0 / T:.6g} [1/s] for a stable discrete task loop at "
                             f"controller.period_s T = {T} s (D T < 2 and K T² + 2 D T < 4; "
                             f"{products})", getattr(gains, damping))
        if k * T * T + 2.0 * d * T >= 4.0:
            raise FieldError(field_path(path, stiffness),
                             f"< (4 − 2 D T)/T² = {(4.0 - 2.0 * d * T) / (T * T):.6g} [1/s²] for "
                             f"a stable discrete task loop at controller.period_s T = {T} s "
                             f"(K T² + 2 D T < 4; {products})", getattr(gains, stiffness))
    K_I = np.diag(matrices.K_I)
    if estimator_integrates and np.max(K_I) * T >= 2.0:
        raise FieldError(field_path(path, "K_I"),
                         f"< 2/T = {2.0 / T:.6g} [1/s] for a stable discrete estimator at "
                         f"controller.period_s T = {T} s (K_I T < 2; here K_I T = "
                         f"{np.max(K_I) * T:.4g})", gains.K_I)
