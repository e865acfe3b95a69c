"""The null-space impedance control law of DESIGN.md §2, as a plain function of the state.

With `τ = B u_q + C q̇ + g` and `u_q = J# (u_v − J̇ q̇) + Z (u_ν − Ż# q̇)` the closed loop
splits into `v̇ = u_v − J B⁻¹ τ_ext` and `ν̇ = u_ν − Z# B⁻¹ τ_ext`, where

    u_v = a_d + D_v e_v + K_v e_t − J B⁻¹ γ
    u_ν = ν̇_d + Λ_ν⁻¹ (μ_ν e_ν + D_ν e_ν + Zᵀ (K_q e_q + D_q ė_q))
    Λ_ν = Zᵀ B Z,   μ_ν = Zᵀ C Z − Λ_ν Ż# Z,   e_ν = ν_d − ν,   e_q = q_d − q.

Here ν_d = ν̇_d = 0 and q̇_d = 0 (a preferred posture, not a joint trajectory).

One evaluation asks the model for its terms at (q, q̇) and for B and J at the two points
q ± h q̇/|q̇| of the central difference that gives Ż# and Ḃ (three context updates, plus
2r bias terms for C Z when r > 1), and computes the basis at all three points at once.
For r = 1, Zᵀ C Z = ½ zᵀ Ḃ z, from the Ḃ the momentum observer needs anyway.

Near singular configurations (`control.singularity`): where σ = σ_min(J B^-1/2) falls below
a threshold, J# becomes the damped J#_λ and Z the damped basis `NullSpaceBasis.damped`, at
all three points of the central difference; above it the law is exactly the undamped one.
With `limits` (`control.limits`), the joint-limit avoidance joins the posture torque, and the
command is then damped near the velocity limits, saturated and rate limited.

For r = 1 the step runs compiled (`control.law_kernel`) wherever it is the undamped law
with diagonal gains: from the model's own table (`ArmModel.tree`, `control.rigid_body_kernel`)
to the torque before the limits in one call, or from the model's terms where it has no
table. The numpy code here (`_numpy_step`), on the model's terms, is the law everywhere
else, and the kernel's yardstick.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np
from pydrake.math import RigidTransform

from nsimp_drake.control.gains import NullSpaceImpedanceGains
from nsimp_drake.control.limits import (
    LIMIT_NAMES,
    ControllerLimits,
    avoidance_torque,
    limit_command,
)
from nsimp_drake.control.model_terms import ArmModel
from nsimp_drake.control.nullspace import (
    NullSpaceBasis,
    central_difference_points,
    dynamically_consistent_inverse,
    nullspace_coriolis,
    nullspace_inverse_and_inertia,
)
from nsimp_drake.control.orientation import orientation_error
from nsimp_drake.control.singularity import (
    SingularityDamping,
    damping_squared,
    lost_motion_damping_torque,
    task_conditioning,
)

ESTIMATORS = ("momentum", "measured", "off", "literal")
"""Disturbance estimators:
- `momentum`: the corrected law `γ̇ = −K_I (γ + τ_ext) − K_γ⁻¹ B⁻¹ Jᵀ e_v`, realized as a
  generalized-momentum observer that needs no torque sensor (state s, γ = s + K_I B q̇);
- `measured`: the same law integrated directly, with τ_ext from a sensor input;
- `off`: γ = 0;
- `literal`: the seed's own law `γ̇ = −K_I γ + τ_ext + K_γ⁻¹ B⁻¹ Jᵀ e_v` (needs τ_ext), which
  settles at γ = K_I⁻¹ τ_ext instead of −τ_ext; kept only to show that it is wrong.
"""
ESTIMATORS_NEEDING_TAU_EXT = ("measured", "literal")


# Made every tick, as is ControlStep: slotted, not frozen (a frozen __init__ costs 1 µs more).
@dataclass(slots=True)
class TaskReference:
    """The desired motion: E's pose, its velocity and acceleration (linear first), and q_d."""

    X_WEd: RigidTransform
    V_WEd: np.ndarray  # [ṗ_d; ω_d] in W [m/s; rad/s], (6,)
    A_WEd: np.ndarray  # [p̈_d; ω̇_d] in W [m/s²; rad/s²], (6,)
    q_d: np.ndarray  # preferred posture [rad], (n,)


@dataclass(slots=True)
class ControlStep:
    """Everything one evaluation of the law produces (task vectors linear first)."""

    tau: np.ndarray  # joint torque command [N m], (n,)
    gamma: np.ndarray  # disturbance estimate γ, which tends to −τ_ext [N m], (n,)
    e_t: np.ndarray  # task error [p_d − p_e; e_o] [m; rad], (m,)
    e_v: np.ndarray  # task velocity error v_d − v [m/s; rad/s], (m,)
    nu: np.ndarray  # null-space velocity ν = Z# q̇, (r,)
    estimator_rate: np.ndarray  # time derivative of the estimator's state, (n,)
    p_WE: np.ndarray  # E's position in the controller's model [m], (3,)
    sigma: float = np.inf  # σ_min(J B^-1/2), how far the task is from a singularity
    damping_sq: float = 0.0  # λ² of the damped inverse (0 above the threshold)
    tau_unlimited: np.ndarray | None = None  # the law's torque before the limits [N m], (n,)
    # How much each limit of `LIMIT_NAMES` acted in this step [N m], (4,).
    limit_activity: np.ndarray = field(default_factory=lambda: np.zeros(len(LIMIT_NAMES)))


@dataclass(frozen=True)
class NullSpaceTerms:
    """The null-space quantities of one state: the basis at q and its rates along q̇."""

    Z: np.ndarray  # basis of null(J), orthonormal columns, (n, r)
    Z_sharp: np.ndarray  # Z# = Λ_ν⁻¹ Zᵀ B, (r, n)
    Lambda: np.ndarray  # Λ_ν = Zᵀ B Z [kg m²], (r, r)
    Z_sharp_dot: np.ndarray  # Ż#, the derivative of Z# along q̇ [1/s], (r, n)
    B_dot: np.ndarray  # Ḃ, the derivative of B along q̇ [kg m²/s], (n, n)


def _times(gain: np.ndarray, x: np.ndarray) -> np.ndarray:
    """gain · x for a gain given by its diagonal (n,) or as a matrix (n, n)."""
    return gain * x if gain.ndim == 1 else gain.dot(x)


class NullSpaceImpedanceLaw:
    """Evaluates the law on a model arm; the LeafSystem only wires ports to `evaluate`.

    Args:
      dynamics: the controller's model of the arm.
      gains: the gain table (validated here for this arm and task size).
      task_dimension: 6 for full pose, 3 for position only.
      estimator: one of `ESTIMATORS`.
      basis: the null-space basis; required when r = n − m > 1, optional for r = 1 (its
        reference then anchors the damped basis near singularities).
      derivative_step: step [rad] of the central difference that gives Ż# and Ḃ.
      singularity: where the damped inverse and basis take over; None for the undamped law
        everywhere (which raises LinAlgError where J loses rank).
      limits: the limits the law enforces on its command; None for none.
      compiled: evaluate the common r = 1 case with the compiled `law_kernel` (the same
        arithmetic, several times faster); False keeps every step in numpy.
    """

    def __init__(self, dynamics: ArmModel, gains: NullSpaceImpedanceGains,
                 task_dimension: int = 6, estimator: str = "momentum",
                 basis: NullSpaceBasis | None = None, derivative_step: float = 1e-5,
                 singularity: SingularityDamping | None = None,
                 limits: ControllerLimits | None = None, compiled: bool = True):
        if estimator not in ESTIMATORS:
            raise ValueError(f"estimator must be one of {ESTIMATORS}, got {estimator!r}")
        self.dynamics = dynamics
        self.n = dynamics.n
        self.m = task_dimension
        self.gains = gains.matrices(self.n, task_dimension)
        # Every gain matrix is diagonal (gains.py): the product with its diagonal is the
        # same number, for a fraction of the cost.
        self._diagonal = {f.name: np.diag(getattr(self.gains, f.name)).copy()
                          for f in fields(self.gains)}
        self.estimator = estimator
        self.derivative_step = derivative_step
        if basis is None:
            if self.n - self.m > 1:
                raise ValueError(
                    f"a task of size {self.m} on {self.n} joints needs an anchored basis "
                    "(NullSpaceBasis.anchored_at the null space of a start posture)"
                )
            basis = NullSpaceBasis(self.n, self.m)
        if (basis.n, basis.m) != (self.n, self.m):
            raise ValueError(f"basis is for n={basis.n}, m={basis.m}; need n={self.n}, m={self.m}")
        self.basis = basis
        self.r = self.n - self.m
        if singularity is not None:
            singularity.validate()
        self.singularity = singularity
        self.limits = limits
        self._kernel = self._tree = None
        if compiled and self.r == 1:
            # Imported here: numba loads in a second, and only a law that runs needs it.
            from nsimp_drake.control import law_kernel
            self._kernel, self._tree_kernel = (law_kernel.r1_law_kernel,
                                               law_kernel.r1_law_kernel_on_tree)
            self._tree = getattr(dynamics, "tree", None)  # None: the model's terms
            self._kernel_constants = law_kernel.kernel_constants(
                self.n, self.m, self._diagonal, estimator,
                0.0 if singularity is None else float(singularity.threshold), limits)
            self._zeros = np.zeros(self.n)
            self._no_previous = np.full(self.n, np.nan)

    def conditioning(self, J: np.ndarray, B_inverse: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(σ, λ²) at J (..., m, n) and B⁻¹ (..., n, n): σ_min(J B^-1/2) and the damping there.

        Without a `singularity` setting σ is not computed (inf) and λ² is 0.
        """
        if self.singularity is None or self.singularity.threshold <= 0.0:
            infinite = np.full(J.shape[:-2], np.inf)
            return infinite, np.zeros_like(infinite)
        sigma = task_conditioning(J, B_inverse)
        if sigma.ndim == 0 and sigma >= self.singularity.threshold:
            return sigma, np.zeros(())  # the common case, without the schedule's arithmetic
        return sigma, damping_squared(sigma, self.singularity)

    def null_space_terms(self, q: np.ndarray, v: np.ndarray, B: np.ndarray | None = None,
                         J: np.ndarray | None = None, damping_sq: float | None = None,
                         model_points: tuple | None = None) -> NullSpaceTerms:
        """Z, Z# and Λ_ν at q [rad], and the rates Ż#, Ḃ along v = q̇ [rad/s].

        The rates are the central difference of `derivative_step` along v/|v|
        (`central_difference_points`): one model call gives B and J at both points, and the
        basis and Z# at all three points are one batched computation. `B` and `J` (its
        first m rows) at q are taken from the model unless given, and so is λ² at q
        (`conditioning`). Where λ² > 0 the basis is the damped one at all three points,
        each with its own λ², anchored and signed as at q: the difference is then that of
        one smooth function, which a singular configuration on a step does not break.
        `model_points` is (B, J, factor) at the difference's points if already computed.
        """
        if B is None or J is None:
            B, J = self.dynamics.mass_matrix(q), self.dynamics.jacobian(q)[: self.m]
        if damping_sq is None:
            damping_sq = float(self.conditioning(J, np.linalg.inv(B))[1])
        difference = central_difference_points(q, v, self.derivative_step)
        if difference is None:
            Z = self.basis(J) if damping_sq == 0.0 else self.basis.damped(J, damping_sq)
            Z_sharp, Lambda = nullspace_inverse_and_inertia(Z, B)
            return NullSpaceTerms(Z, Z_sharp, Lambda, np.zeros_like(Z_sharp), np.zeros_like(B))
        if model_points is None:
            points, factor = difference
            B_points, J_points = self.dynamics.mass_matrices_and_jacobians(points)
        else:
            B_points, J_points, factor = model_points
        Js = np.concatenate((J[None], J_points[:, : self.m]))
        if damping_sq == 0.0:
            Zs = self.basis(Js)
        else:
            _, side_damping = self.conditioning(Js[1:], np.linalg.inv(B_points))
            Zs = self.basis.damped(Js, np.concatenate(([damping_sq], side_damping)))
        Z_sharps, Lambdas = nullspace_inverse_and_inertia(Zs, np.concatenate((B[None], B_points)))
        return NullSpaceTerms(Zs[0], Z_sharps[0], Lambdas[0], (Z_sharps[1] - Z_sharps[2]) * factor,
                              (B_points[0] - B_points[1]) * factor)

    def initial_estimator_state(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """The estimator state that starts γ at 0: s(0) = −K_I B q̇ for `momentum`."""
        if self.estimator == "momentum":
            return -self.gains.K_I @ self.dynamics.mass_matrix(q) @ v
        return np.zeros(self.n)

    def evaluate(self, q: np.ndarray, v: np.ndarray, reference: TaskReference,
                 estimator_state: np.ndarray, tau_ext_measured: np.ndarray | None = None,
                 K_q: np.ndarray | None = None, D_q: np.ndarray | None = None,
                 tau_previous: np.ndarray | None = None) -> ControlStep:
        """One evaluation of the law at joint state (q [rad], v = q̇ [rad/s]).

        `K_q` [N m/rad] and `D_q` [N m s/rad], each a matrix (n, n) or its diagonal (n,),
        override the null-space joint stiffness and damping of the gains, e.g. when a user
        tunes them live. `tau_previous` [N m] is the last command, for the torque-rate limit
        (none without it).
        """
        d = self._diagonal
        if self.estimator in ESTIMATORS_NEEDING_TAU_EXT and tau_ext_measured is None:
            raise ValueError(f"estimator {self.estimator!r} needs a measured tau_ext")
        K_q = d["K_q"] if K_q is None else np.asarray(K_q, float)
        D_q = d["D_q"] if D_q is None else np.asarray(D_q, float)
        inputs = (q, v, reference, estimator_state, tau_ext_measured, K_q, D_q, tau_previous)
        step, terms, model_points = None, None, None
        if self._kernel is not None and K_q.ndim == 1 and D_q.ndim == 1:
            if self._tree is not None:
                step = self._tree_step(*inputs)
            else:
                terms = self.dynamics.terms(q, v)
                step, model_points = self._compiled_step(*inputs, terms)
        if step is None:  # not the kernel's step, or it declined
            if terms is None:
                terms = self.dynamics.terms(q, v)
            step = self._numpy_step(*inputs, terms, model_points)
        return step

    def _limited_step(self, tau, rate, gamma, e_t, e_v, nu, sigma, damping_sq, v, tau_previous,
                      p_WE, activity, may_limit: bool = True) -> ControlStep:
        """The step, with the command after `limit_command` (where `may_limit`) and the
        observer's rate for the torque the arm receives."""
        command = tau
        if self.limits is not None and may_limit:
            command = limit_command(tau, v, tau_previous, self.limits, activity)
            if command is not tau and self.estimator == "momentum":
                # The observer integrates τ + Cᵀ q̇ − g with the torque the arm receives.
                rate = rate - self._diagonal["K_I"] * (command - tau)
        return ControlStep(tau=command, gamma=gamma, e_t=e_t, e_v=e_v, nu=nu,
                           estimator_rate=rate, p_WE=p_WE, sigma=sigma, damping_sq=damping_sq,
                           tau_unlimited=tau, limit_activity=activity)

    def _tree_step(self, q, v, reference, estimator_state, tau_ext_measured, K_q, D_q,
                   tau_previous) -> ControlStep | None:
        """The step of `law_kernel.r1_law_kernel_on_tree` (the model's terms too), or None."""
        *result, X_WE = self._tree_kernel(
            self._tree, self.derivative_step, q, v, *self._kernel_inputs(
                reference, estimator_state, tau_ext_measured, K_q, D_q, tau_previous))
        return self._kernel_step(result, v, tau_previous, X_WE[:, 3])

    def _compiled_step(self, q, v, reference, estimator_state, tau_ext_measured, K_q, D_q,
                       tau_previous, terms) -> tuple[ControlStep | None, tuple | None]:
        """(the step from `law_kernel.r1_law_kernel`, or None where the kernel declines: a step
        the numpy law must take, damped or J without full rank; and the model's (B, J,
        factor) at the points of the central difference, None at rest, for that step)."""
        m = self.m
        difference = central_difference_points(q, v, self.derivative_step)
        model_points = None
        if difference is None:  # at rest the rates Ż# and Ḃ are 0: both points are q
            B_points, J_points = np.array((terms.B, terms.B)), np.array((terms.J, terms.J))
            factor = 0.0
        else:
            points, factor = difference
            B_points, J_points = self.dynamics.mass_matrices_and_jacobians(points)
            model_points = (B_points, J_points, factor)
        X_WEd, *inputs = self._kernel_inputs(reference, estimator_state, tau_ext_measured, K_q,
                                             D_q, tau_previous)
        result = self._kernel(terms.B, terms.Cv, terms.g, terms.J[:m], terms.Jdot_v[:m],
                              B_points, J_points[:, :m], factor, q, v, X_WEd,
                              terms.X_WE.GetAsMatrix34(), *inputs)
        step = self._kernel_step(result, v, tau_previous, terms.X_WE.translation())
        return step, None if step is not None else model_points

    def _kernel_inputs(self, reference, estimator_state, tau_ext_measured, K_q, D_q,
                       tau_previous) -> tuple:
        """The kernels' arguments after the model's: X_WEd [R | p], v_d, a_d, q_d, the
        estimator state, τ_ext, K_q, D_q, the last command and the constants."""
        m = self.m
        return (reference.X_WEd.GetAsMatrix34(), reference.V_WEd[:m], reference.A_WEd[:m],
                reference.q_d, np.asarray(estimator_state, float),
                self._zeros if tau_ext_measured is None else np.asarray(tau_ext_measured, float),
                K_q, D_q,
                self._no_previous if tau_previous is None else np.asarray(tau_previous, float),
                self._kernel_constants)

    def _kernel_step(self, result, v, tau_previous, p_WE) -> ControlStep | None:
        """The step from a kernel's (ok, outputs, ν, σ, through, may_limit), None if not ok."""
        ok, outputs, nu, sigma, through, may_limit = result
        if not ok:
            return None
        n, m = self.n, self.m
        activity = np.zeros(len(LIMIT_NAMES))
        activity[2] = through
        return self._limited_step(outputs[:n], outputs[n:2 * n], outputs[2 * n:3 * n],
                                  outputs[3 * n:3 * n + m], outputs[3 * n + m:], np.array([nu]),
                                  float(sigma), 0.0, v, tau_previous, p_WE, activity, may_limit)

    def _numpy_step(self, q, v, reference, estimator_state, tau_ext_measured, K_q, D_q,
                    tau_previous, terms, model_points: tuple | None = None) -> ControlStep:
        """The step, with numpy throughout (`model_points` as `null_space_terms` takes them)."""
        m, d = self.m, self._diagonal
        B, J, Jdot_v = terms.B, terms.J[:m], terms.Jdot_v[:m]
        # ndarray.dot rather than @ throughout: the same product, with less overhead on
        # arrays this small.
        e_t = reference.X_WEd.translation() - terms.X_WE.translation()
        if m == 6:
            e_t = np.concatenate((e_t, orientation_error(reference.X_WEd.rotation(),
                                                         terms.X_WE.rotation())))
        e_v = reference.V_WEd[:m] - J.dot(v)

        B_inverse = np.linalg.inv(B)
        sigma, damping_sq = (float(x) for x in self.conditioning(J, B_inverse))
        null = self.null_space_terms(q, v, B, J, damping_sq, model_points)
        Z, Lambda_nu, Z_sharp_dot = null.Z, null.Lambda, null.Z_sharp_dot
        nu = null.Z_sharp.dot(v)

        gamma = self._gamma(estimator_state, B, v)
        J_sharp = dynamically_consistent_inverse(J, B, B_inverse, damping_sq)
        u_v = reference.A_WEd[:m] + d["D_v"] * e_v + d["K_v"] * e_t - J.dot(B_inverse.dot(gamma))

        CZ = None if self.r == 1 else self.dynamics.coriolis_times(q, v, Z)
        mu_nu = nullspace_coriolis(Z, Lambda_nu, Z_sharp_dot, null.B_dot, CZ)
        e_nu = -nu
        # K_q e_q + D_q ė_q with e_q = q_d − q and ė_q = −q̇.
        posture = _times(K_q, reference.q_d - q) - _times(D_q, v)
        avoidance = None if self.limits is None else avoidance_torque(q, self.limits)
        if avoidance is not None:
            posture = posture + avoidance
        impedance = mu_nu.dot(e_nu) + d["D_nu"] * e_nu + Z.T.dot(posture)
        u_nu = impedance / Lambda_nu[0] if self.r == 1 else np.linalg.solve(Lambda_nu, impedance)

        B_u_q = B.dot(J_sharp.dot(u_v - Jdot_v) + Z.dot(u_nu - Z_sharp_dot.dot(v)))
        if damping_sq > 0.0:  # damp the motion that neither the damped task nor Z controls
            B_u_q = B_u_q + lost_motion_damping_torque(
                J, B, Z, damping_sq, self.singularity.lost_motion_damping, v)
        tau = B_u_q + terms.Cv + terms.g

        cross_term = B_inverse.dot(J.T.dot(e_v)) / d["K_gamma"]
        if self.estimator == "momentum":
            # τ + Cᵀ q̇ − g = B u_q + Ḃ q̇, with Cᵀ q̇ = Ḃ q̇ − C q̇.
            rate = -d["K_I"] * (gamma + B_u_q + null.B_dot.dot(v)) - cross_term
        elif self.estimator == "measured":
            rate = -d["K_I"] * (gamma + tau_ext_measured) - cross_term
        elif self.estimator == "literal":
            rate = -d["K_I"] * gamma + tau_ext_measured + cross_term
        else:
            rate = np.zeros(self.n)
        activity = np.zeros(len(LIMIT_NAMES))
        if avoidance is not None:  # the torque it adds: B Z Λ_ν⁻¹ Zᵀ τ_jl
            through = Z.T.dot(avoidance)
            through = (through / Lambda_nu[0] if self.r == 1
                       else np.linalg.solve(Lambda_nu, through))
            activity[2] = np.max(np.abs(B.dot(Z.dot(through))))
        return self._limited_step(tau, rate, gamma, e_t, e_v, nu, sigma, damping_sq, v,
                                  tau_previous, terms.X_WE.translation(), activity)

    def _gamma(self, estimator_state: np.ndarray, B: np.ndarray, v: np.ndarray) -> np.ndarray:
        if self.estimator == "momentum":
            return estimator_state + self._diagonal["K_I"] * B.dot(v)
        if self.estimator == "off":
            return np.zeros(self.n)
        return np.asarray(estimator_state, float)
