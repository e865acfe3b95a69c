"""What the safety monitor checks at each control step, as one plain function.

A run trips on the first step where any of these holds, checked in this order:

- `nan`: a NaN or infinity in the state or the commanded torque;
- `torque_limit`: a commanded torque beyond its joint's effort limit, |τ_i| > τ_max,i;
- `position_limit`: a joint beyond its position limits;
- `velocity_limit`: a joint beyond its velocity limit, |q̇_i| > q̇_max,i;
- `task_error`: the hand's position error ‖p_d − p_e‖ beyond a bound (5 cm by default);
- `external_torque`: an external joint torque beyond a bound, |τ_ext,i| > bound_i (by
  default each joint's effort limit: a push the motors could not hold).

The limits are the arm model's (`limits.JointLimits`); the two bounds are scenario settings.
"""

# No `from __future__ import annotations`: yaml_load_typed reads real annotation types.
from dataclasses import dataclass, field

import numpy as np

from nsimp_drake.control.limits import JointLimits
from nsimp_drake.validation import check_flag, check_number, check_vector, field_path

__all__ = ["TRIP_KINDS", "SafetyBounds", "SafetyMonitorConfig", "Trip", "first_trip"]

TRIP_KINDS = ("nan", "torque_limit", "position_limit", "velocity_limit", "task_error",
              "external_torque")


@dataclass
class SafetyMonitorConfig:
    """The safety monitor in every diagram (module docstring): it stops a run at the first
    step that breaks a bound, and the run ends `tripped`."""

    # Watch the run; false leaves the monitor out.
    enabled: bool = True
    # The largest position error ‖p_d − p_e‖ of the hand before the run trips [m], > 0.
    max_position_error_m: float = 0.05
    # The largest external joint torque |τ_ext,i| before the run trips [N m], 1 or n entries,
    # each > 0; empty means each joint's effort limit.
    max_external_torque_Nm: list[float] = field(default_factory=list)

    def validate(self, n: int, path: str = "monitor") -> None:
        """Raises FieldError naming the field and its allowed range (n joints)."""
        check_flag(field_path(path, "enabled"), self.enabled)
        check_number(field_path(path, "max_position_error_m"), self.max_position_error_m, 0.0,
                     low_open=True, unit="m")
        if self.max_external_torque_Nm:
            check_vector(field_path(path, "max_external_torque_Nm"), self.max_external_torque_Nm,
                         n, 0.0, low_open=True, unit="N m", broadcast=True)

    def bounds(self, limits: JointLimits) -> "SafetyBounds":
        """The bounds for an arm with these limits."""
        self.validate(limits.effort.size)
        external = (np.broadcast_to(np.asarray(self.max_external_torque_Nm, float),
                                    limits.effort.shape)
                    if self.max_external_torque_Nm else limits.effort)
        return SafetyBounds(limits, self.max_position_error_m, np.array(external, float))


@dataclass(frozen=True)
class SafetyBounds:
    """Everything `first_trip` compares against, and `box`: the joint checks as (centre,
    half width) of [τ; q; q̇; τ_ext] (4n each), for `clearly_inside` and
    `safety_kernel.clearly_safe`."""

    limits: JointLimits
    max_position_error_m: float  # [m]
    max_external_torque_Nm: np.ndarray  # (n,) [N m]

    def __post_init__(self):
        # The joint checks as one box |[τ; q; q̇; τ_ext] − centre| <= half width, shrunk by a
        # relative 1e-12 so that a state inside it is inside every exact bound.
        limits = self.limits
        zeros = np.zeros_like(limits.effort)
        lower, upper = limits.position_lower, limits.position_upper
        bounded = np.isfinite(lower) & np.isfinite(upper)  # an unlimited joint: centre 0, ±inf
        middle = np.where(bounded, (lower + upper) / 2, 0.0)
        position_half = np.where(bounded, (upper - lower) / 2, np.inf)
        centre = np.concatenate((zeros, middle, zeros, zeros))
        half = np.concatenate((limits.effort, position_half, limits.velocity,
                               self.max_external_torque_Nm))
        object.__setattr__(self, "box", (centre, half * (1.0 - 1e-12)))

    def clearly_inside(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray,
                       tau_ext: np.ndarray | None) -> bool:
        """True if every joint check passes with room to spare (one vector comparison: the
        common case); False if one may trip, or on a NaN (then `first_trip` decides)."""
        centre, half = self.box
        if tau_ext is None:
            x = np.concatenate((tau, q, v))
            size = x.size
            return bool((np.abs(x - centre[:size]) <= half[:size]).all())
        return bool((np.abs(np.concatenate((tau, q, v, tau_ext)) - centre) <= half).all())


@dataclass(frozen=True)
class Trip:
    """Why a step tripped: the check of `TRIP_KINDS`, the joint (index, or -1), the value that
    broke the bound and the bound (in the check's units: N m, rad, rad/s or m)."""

    kind: str
    joint: int
    value: float
    bound: float

    def describe(self, joint_names: list[str]) -> str:
        """One line, e.g. "joint_4 beyond its velocity limit: |q̇| = 1.42 > 1.309 rad/s"."""
        name = joint_names[self.joint] if self.joint >= 0 else ""
        if self.kind == "nan":
            return "a NaN or infinity in the state or the commanded torque"
        if self.kind == "task_error":
            return (f"hand position error {self.value * 1e3:.1f} mm beyond the bound "
                    f"{self.bound * 1e3:.1f} mm (monitor.max_position_error_m)")
        text = {"torque_limit": ("commanded torque beyond its effort limit", "|τ|", "N m"),
                "position_limit": ("beyond its position limit", "q", "rad"),
                "velocity_limit": ("beyond its velocity limit", "|q̇|", "rad/s"),
                "external_torque": (("external torque beyond the bound of "
                                     "monitor.max_external_torque_Nm"), "|τ_ext|", "N m")}
        what, symbol, unit = text[self.kind]
        relation = "<" if self.kind == "position_limit" and self.value < self.bound else ">"
        return f"{name} {what}: {symbol} = {self.value:.6g} {relation} {self.bound:.6g} {unit}"


def _first_beyond(values: np.ndarray, bounds: np.ndarray) -> int:
    """Index of the joint whose |value| most exceeds its bound, relative to it; −1 if none."""
    excess = np.abs(values) / bounds
    worst = int(np.argmax(excess))
    return worst if excess[worst] > 1.0 else -1


def first_trip(q: np.ndarray, v: np.ndarray, tau: np.ndarray, tau_ext: np.ndarray | None,
               position_error_m: float, bounds: SafetyBounds) -> Trip | None:
    """The first check of `TRIP_KINDS` that this step breaks, or None.

    q [rad], v [rad/s], tau (the command) [N m], tau_ext [N m] (None: not checked),
    position_error_m = ‖p_d − p_e‖ [m].
    """
    if bounds.clearly_inside(q, v, tau, tau_ext):
        if not position_error_m <= bounds.max_position_error_m:
            return Trip("task_error", -1, float(position_error_m), bounds.max_position_error_m)
        return None
    limits = bounds.limits
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v)) and np.all(np.isfinite(tau))):
        return Trip("nan", -1, float("nan"), float("nan"))
    joint = _first_beyond(tau, limits.effort)
    if joint >= 0:
        return Trip("torque_limit", joint, float(abs(tau[joint])), float(limits.effort[joint]))
    below, above = q < limits.position_lower, q > limits.position_upper
    if below.any() or above.any():
        joint = int(np.argmax(below | above))
        bound = limits.position_lower[joint] if below[joint] else limits.position_upper[joint]
        return Trip("position_limit", joint, float(q[joint]), float(bound))
    joint = _first_beyond(v, limits.velocity)
    if joint >= 0:
        return Trip("velocity_limit", joint, float(abs(v[joint])), float(limits.velocity[joint]))
    if not position_error_m <= bounds.max_position_error_m:
        return Trip("task_error", -1, float(position_error_m), bounds.max_position_error_m)
    if tau_ext is not None:
        joint = _first_beyond(tau_ext, bounds.max_external_torque_Nm)
        if joint >= 0:
            return Trip("external_torque", joint, float(abs(tau_ext[joint])),
                        float(bounds.max_external_torque_Nm[joint]))
    return None
