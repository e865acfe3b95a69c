"""Disturbance descriptions and the external torque they cause, as plain functions."""


from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from nsimp_drake.validation import check_number, check_vector, field_path


@dataclass
class ForcePulse:
    """A force on one link for a while, like a collision, held constant in W."""

    # Label in logs and plots.
    name: str = "collision"
    # Body the force acts on (a link name of the model); empty means the arm's elbow body.
    body: str = ""
    # Point of application Bq, from the body origin Bo, in the body frame B [m]; empty means
    # the arm's elbow push point on its elbow body, else the body origin.
    p_BoBq_B: list[float] = field(default_factory=list)
    # The force, in the world frame W [N].
    force_W: list[float] = field(default_factory=lambda: [0.0, 50.0, 0.0])
    # Start time [s].
    start_s: float = 3.0
    # Duration [s].
    duration_s: float = 0.1

    def validate(self, path: Optional[str] = None) -> None:
        """Raises FieldError naming the field (under `path`, e.g. disturbances[0])."""
        path = path or f"disturbances[{self.name}]"
        check_vector(field_path(path, "p_BoBq_B"), self.p_BoBq_B, 3, unit="m")
        check_vector(field_path(path, "force_W"), self.force_W, 3, unit="N")
        _check_window(path, self.start_s, self.duration_s)


@dataclass
class NullSpaceTorque:
    """A pure null-space generalized force `τ_app = B Z w` on the plant.

    It gives the arm the null-space acceleration w and no task-space acceleration
    (J B⁻¹ τ_app = J Z w = 0), so an ideal controller keeps the hand exactly still.
    B and Z are those of the simulated plant. On and off follow a smooth ramp.
    """

    # Label in logs and plots.
    name: str = "nullspace_push"
    # Null-space acceleration w [rad/s² along the unit null-space basis], r entries.
    acceleration: list[float] = field(default_factory=lambda: [6.0])
    # Start time [s].
    start_s: float = 2.0
    # Duration [s], including the ramps.
    duration_s: float = 2.0
    # Duration of each cosine ramp up and down [s]; 0 gives a step.
    ramp_s: float = 0.2

    def validate(self, path: Optional[str] = None) -> None:
        """Raises FieldError naming the field (under `path`, e.g. disturbances[0])."""
        path = path or f"disturbances[{self.name}]"
        check_vector(field_path(path, "acceleration"), self.acceleration, None, unit="rad/s²")
        duration = _check_window(path, self.start_s, self.duration_s)
        check_number(field_path(path, "ramp_s"), self.ramp_s, 0.0, 0.5 * duration,
                     unit="s, at most half of duration_s")

    def profile(self, t: float) -> float:
        """Scale in [0, 1] at time t [s]: cosine ramps at both ends."""
        local = t - self.start_s
        if local < 0.0 or local >= self.duration_s:
            return 0.0
        if self.ramp_s == 0.0:
            return 1.0
        edge = min(local, self.duration_s - local) / self.ramp_s
        return 1.0 if edge >= 1.0 else 0.5 - 0.5 * np.cos(np.pi * edge)


@dataclass
class JointTorque:
    """A constant external joint torque τ_ext (the seed's sign: the plant feels −τ_ext)."""

    # Label in logs and plots.
    name: str = "joint_load"
    # τ_ext [N m], n entries.
    tau_ext: list[float] = field(default_factory=lambda: [0.0, 5.0, 0.0, 3.0, 0.0, 1.0, 0.0])
    # Start time [s].
    start_s: float = 0.0
    # Duration [s].
    duration_s: float = 1e9

    def validate(self, path: Optional[str] = None) -> None:
        """Raises FieldError naming the field (under `path`, e.g. disturbances[0])."""
        path = path or f"disturbances[{self.name}]"
        check_vector(field_path(path, "tau_ext"), self.tau_ext, None, unit="N m")
        _check_window(path, self.start_s, self.duration_s)


Disturbance = ForcePulse | NullSpaceTorque | JointTorque


def is_active(disturbance: Disturbance, t: float) -> bool:
    """True while the disturbance acts, on [start, start + duration)."""
    return disturbance.start_s <= t < disturbance.start_s + disturbance.duration_s


def _check_window(path: str, start_s: float, duration_s: float) -> float:
    check_number(field_path(path, "start_s"), start_s, 0.0, unit="s")
    return check_number(field_path(path, "duration_s"), duration_s, 0.0, low_open=True, unit="s")
