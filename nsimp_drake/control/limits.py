"""The limits the null-space impedance controller enforces on itself, as plain functions.

They come from the arm's model (`JointLimits`) and act in this order on each command:

1. Joint-limit avoidance, inside the law: within a margin δ of a position limit a spring
   pushes the joint back, `τ_jl,i = k (δ − d_i)` away from the limit (d_i its distance to it),
   and the law adds it to the posture torque of the null-space impedance, so it acts only
   through `Zᵀ`: `u_ν = Λ_ν⁻¹ (… + Zᵀ (K_q e_q + D_q ė_q + τ_jl))`. The task does not feel it
   (the closed loop of the hand is unchanged); a joint the null space cannot move (the
   elbow of a 7-joint arm with a spherical wrist, whose angle the hand's pose fixes) is
   not helped by it either.
2. Joint-velocity limiting: a damping torque `τ_v,i = −d_i q̇_i` that is zero below a fraction
   ρ₀ of the velocity limit and grows as `d_max,i ((ρ − ρ₀)/(1 − ρ₀))²` with ρ = |q̇_i|/q̇_max,i,
   up to d_max,i at the limit (C¹, and dissipative: it only ever removes energy). It acts in
   joint space, so it slows the hand too: speed is worth more than tracking there.
3. Torque saturation: each joint's command clipped to ±its effort limit.
4. Torque rate: each joint's command moves by at most Δτ_max,i per control step from the
   previous command (franka_ros' example controllers do this with 1 N m per 1 ms step).

(3) then (4) keeps the command within the effort limits: clipping toward an interval that
holds the previous command never moves it further from it. The momentum observer is fed
the limited command, the torque the arm receives, so a clip is not mistaken for a
disturbance.
"""

# No `from __future__ import annotations`: yaml_load_typed reads real annotation types.
from dataclasses import dataclass, field

import numpy as np

from nsimp_drake.validation import check_flag, check_number, check_vector, field_path

__all__ = ["LIMIT_NAMES", "ControllerLimits", "ControllerLimitsConfig", "JointLimits",
           "avoidance_torque", "joint_limit_torque", "limit_command", "rate_limited", "saturated",
           "velocity_damping_torque"]

LIMIT_NAMES = ("torque_saturation", "torque_rate", "joint_limit_avoidance", "velocity_damping")
"""The limits in the order of `ControlStep.limit_activity`; each entry is the largest amount
the limit acted by in that step [N m]: the largest clip for saturation and rate, the largest
torque it added for avoidance (B Z u, through the null space) and velocity damping."""


@dataclass(frozen=True)
class JointLimits:
    """An arm's joint limits, per joint in velocity order (velocity and effort symmetric)."""

    position_lower: np.ndarray  # [rad]
    position_upper: np.ndarray  # [rad]
    velocity: np.ndarray  # |q̇| ≤ velocity [rad/s]
    effort: np.ndarray  # |τ| ≤ effort [N m]


@dataclass
class ControllerLimitsConfig:
    """Which limits the controller enforces and how (module docstring); all on by default."""

    # Clip each joint's command to ±its effort limit.
    torque_saturation: bool = True
    # Limit how fast each joint's command may change.
    torque_rate_limit: bool = True
    # The largest rate of change of each joint's command [N m/s], 1 or n entries; empty means
    # 100 × its effort limit per second (from zero to the limit in 10 ms: 32 N m per 1 ms step
    # on a 320 N m joint, 4 N m on a 40 N m one). franka_ros uses 1000 N m/s.
    torque_rate_Nm_s: list[float] = field(default_factory=list)
    # Push joints away from their position limits through the null space.
    joint_limit_avoidance: bool = True
    # Distance from a position limit within which the avoidance spring acts [rad], > 0.
    joint_limit_margin_rad: float = 0.2
    # Stiffness of the avoidance spring [N m/rad], > 0: its torque is k × the depth inside
    # the margin.
    joint_limit_stiffness_Nm_rad: float = 400.0
    # Damp joints that near their velocity limits.
    velocity_limiting: bool = True
    # Fraction ρ₀ of each joint's velocity limit where the damping starts, in (0, 1).
    velocity_damping_onset: float = 0.95
    # The damping reached at the velocity limit [N m s/rad], 1 or n entries; empty means each
    # joint's effort limit over its velocity limit (the damping torque at the limit speed is
    # the effort limit).
    velocity_damping_Nms_rad: list[float] = field(default_factory=list)

    def validate(self, n: int, path: str = "controller.limits") -> None:
        """Raises FieldError naming the field and its allowed range (n joints)."""
        for name in ("torque_saturation", "torque_rate_limit", "joint_limit_avoidance",
                     "velocity_limiting"):
            check_flag(field_path(path, name), getattr(self, name))
        if self.torque_rate_Nm_s:
            check_vector(field_path(path, "torque_rate_Nm_s"), self.torque_rate_Nm_s, n, 0.0,
                         low_open=True, unit="N m/s", broadcast=True)
        check_number(field_path(path, "joint_limit_margin_rad"), self.joint_limit_margin_rad,
                     0.0, low_open=True, unit="rad")
        check_number(field_path(path, "joint_limit_stiffness_Nm_rad"),
                     self.joint_limit_stiffness_Nm_rad, 0.0, low_open=True, unit="N m/rad")
        check_number(field_path(path, "velocity_damping_onset"), self.velocity_damping_onset,
                     0.0, 1.0, low_open=True, high_open=True)
        if self.velocity_damping_Nms_rad:
            check_vector(field_path(path, "velocity_damping_Nms_rad"),
                         self.velocity_damping_Nms_rad, n, 0.0, low_open=True,
                         unit="N m s/rad", broadcast=True)

    def resolve(self, limits: JointLimits, period_s: float) -> "ControllerLimits":
        """The limits as arrays for an arm with these `limits` and control period [s]."""
        n = limits.effort.size
        self.validate(n)

        def per_joint(values, default):
            return np.asarray(default if not values else np.broadcast_to(values, (n,)), float)

        step = None
        if self.torque_rate_limit:
            step = per_joint(self.torque_rate_Nm_s, 100.0 * limits.effort) * period_s
        margin = self.joint_limit_margin_rad if self.joint_limit_avoidance else None
        onset = self.velocity_damping_onset if self.velocity_limiting else None
        return ControllerLimits(
            limits=limits,
            effort=limits.effort if self.torque_saturation else None,
            torque_step=step,
            margin=margin,
            stiffness=self.joint_limit_stiffness_Nm_rad,
            velocity_onset=onset,
            velocity_damping=per_joint(self.velocity_damping_Nms_rad,
                                       limits.effort / limits.velocity),
            margin_lower=None if margin is None else limits.position_lower + margin,
            margin_upper=None if margin is None else limits.position_upper - margin,
            onset_speed=None if onset is None else onset * limits.velocity,
        )


@dataclass(frozen=True)
class ControllerLimits:
    """The limits the law applies, resolved for one arm; a None turns that limit off."""

    limits: JointLimits
    effort: np.ndarray | None  # ±effort [N m] for the saturation
    torque_step: np.ndarray | None  # Δτ_max per control step [N m]
    margin: float | None  # δ [rad] of the joint-limit avoidance
    stiffness: float  # k [N m/rad] of the avoidance spring
    velocity_onset: float | None  # ρ₀ of the velocity damping
    velocity_damping: np.ndarray  # d_max [N m s/rad] at the velocity limit
    # Where each acts, to tell cheaply that it does not: the edges of the avoidance margin
    # [rad] and the speeds where the damping starts [rad/s].
    margin_lower: np.ndarray | None = None
    margin_upper: np.ndarray | None = None
    onset_speed: np.ndarray | None = None


def avoidance_torque(q: np.ndarray, limits: ControllerLimits) -> np.ndarray | None:
    """τ_jl [N m] of the joint-limit avoidance at q [rad], or None where it does not act."""
    if limits.margin is None or not ((q < limits.margin_lower) | (q > limits.margin_upper)).any():
        return None
    return joint_limit_torque(q, limits.limits.position_lower, limits.limits.position_upper,
                              limits.margin, limits.stiffness)


def limit_command(tau: np.ndarray, v: np.ndarray, tau_previous: np.ndarray | None,
                  limits: ControllerLimits, activity: np.ndarray) -> np.ndarray:
    """The command [N m] after the velocity damping, the saturation and the rate limit
    (steps 2 to 4 of the module docstring) of the law's torque `tau` at q̇ = v [rad/s].

    Writes how much each acted into `activity` (indexed as `LIMIT_NAMES`). Where none acts it
    returns `tau` itself; each is tested first with one comparison, which is all the common
    case costs.
    """
    if limits.velocity_onset is not None and (np.abs(v) > limits.onset_speed).any():
        damping = velocity_damping_torque(v, limits.limits.velocity, limits.velocity_onset,
                                          limits.velocity_damping)
        activity[3] = np.max(np.abs(damping))
        tau = tau + damping
    if limits.effort is not None and (np.abs(tau) > limits.effort).any():
        clipped = saturated(tau, limits.effort)
        activity[0] = np.max(np.abs(tau - clipped))
        tau = clipped
    if limits.torque_step is not None and tau_previous is not None:
        change = tau - tau_previous
        if (np.abs(change) > limits.torque_step).any():
            limited = rate_limited(tau, tau_previous, limits.torque_step)
            activity[1] = np.max(np.abs(tau - limited))
            tau = limited
    return tau


def joint_limit_torque(q: np.ndarray, lower: np.ndarray, upper: np.ndarray, margin: float,
                       stiffness: float) -> np.ndarray:
    """τ_jl [N m] (n,): k (δ − d) away from each limit the joint is within δ of, else 0.

    The gradient of the potential ½ k Σ max(0, δ − d_i)² (d_i the distance of q_i [rad] to
    its lower or upper limit), with the sign that moves the joint back inside.
    """
    return stiffness * (np.maximum(0.0, margin - (q - lower))
                        - np.maximum(0.0, margin - (upper - q)))


def velocity_damping_torque(v: np.ndarray, velocity_limit: np.ndarray, onset: float,
                            damping: np.ndarray) -> np.ndarray:
    """τ_v = −d(ρ) q̇ [N m] (n,), ρ = |q̇|/q̇_max: 0 below `onset`, d_max ((ρ − ρ₀)/(1 − ρ₀))²
    up to the limit, d_max beyond it."""
    excess = np.clip((np.abs(v) / velocity_limit - onset) / (1.0 - onset), 0.0, 1.0)
    return -damping * excess * excess * v


def saturated(tau: np.ndarray, effort: np.ndarray) -> np.ndarray:
    """τ [N m] clipped to ±effort."""
    return np.minimum(np.maximum(tau, -effort), effort)


def rate_limited(tau: np.ndarray, tau_previous: np.ndarray, max_step: np.ndarray) -> np.ndarray:
    """τ [N m] moved at most `max_step` per joint from `tau_previous` (τ itself, to the bit,
    on the joints within it)."""
    step = tau - tau_previous
    return np.where(np.abs(step) > max_step, tau_previous + np.clip(step, -max_step, max_step),
                    tau)
