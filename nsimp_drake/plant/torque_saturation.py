"""Torque limits: Drake's `Saturation` at the model's effort limits, and counting saturated steps.

The limits are the plant's joint-actuator effort limits, i.e. the arm's (`Arm.limits`:
the model file's `<limit effort>`, or the scenario's override).

Note: a discrete `MultibodyPlant` itself clamps its actuation input to the actuators'
effort limits (checked on Drake 1.51: 1000 N m on joint 7 accelerates it exactly like
40 N m). So "no torque limits" requires removing them from the plant
(`remove_plant_effort_limits`), and with limits on, the explicit `Saturation` makes
the clamp visible on a port (for logging) instead of hiding it inside the plant.
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder, OutputPort
from pydrake.systems.primitives import Saturation

TORQUE_LIMITS_NAME = "torque_limits"


def effort_limits(plant: MultibodyPlant) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) effort limits [N m] of a finalized plant's actuators, in actuation order."""
    return np.asarray(plant.GetEffortLowerLimits(), float), np.asarray(plant.GetEffortUpperLimits(), float)


def remove_plant_effort_limits(plant: MultibodyPlant) -> None:
    """Makes `plant` apply any actuation (sets every effort limit to +∞; works after Finalize).

    Call it before any context is created, when torque limits are disabled.
    """
    plant.RemoveAllJointActuatorEffortLimits()


def add_torque_limits(builder: DiagramBuilder, plant: MultibodyPlant, commanded_port: OutputPort,
                      name: str = TORQUE_LIMITS_NAME) -> OutputPort:
    """Adds a `Saturation` named `name` at `plant`'s effort limits, fed by `commanded_port`.

    Returns the saturated torque output [N m], to connect to the plant's actuation
    input (and to log as the applied torque). Raises ValueError if the plant has no
    finite effort limits (none in the model, or removed) or the port size differs.
    """
    lower, upper = effort_limits(plant)
    if not (np.all(np.isfinite(lower)) and np.all(np.isfinite(upper))):
        raise ValueError(
            f"add_torque_limits needs finite effort limits on every actuator, got lower {lower}, "
            f"upper {upper} [N m]"
        )
    if commanded_port.size() != lower.size:
        raise ValueError(
            f"commanded torque port has size {commanded_port.size()}, the plant has {lower.size} actuators"
        )
    saturation = builder.AddNamedSystem(name, Saturation(min_value=lower, max_value=upper))
    builder.Connect(commanded_port, saturation.get_input_port())
    return saturation.get_output_port()


def count_saturated_steps(tau_commanded: np.ndarray, limits) -> tuple[np.ndarray, int]:
    """Counts the control steps at which the command exceeds the torque limits.

    `tau_commanded` is (steps, n) [N m], time first (as in a RunLog). `limits` is either
    an (n,) array of symmetric magnitudes |τ_i| ≤ limit_i, or a pair (lower, upper) of
    (n,) arrays. A step saturates joint i when its command lies strictly outside the
    limits. Returns (per_joint, total): per_joint (n,) ints counts the steps each joint
    is saturated; total counts the steps at which AT LEAST ONE joint is saturated (so
    total ≤ per_joint.sum()).
    """
    tau = np.asarray(tau_commanded, dtype=float)
    if tau.ndim != 2:
        raise ValueError(f"tau_commanded must be (steps, n), got shape {tau.shape}")
    if isinstance(limits, tuple) and len(limits) == 2:
        lower, upper = (np.asarray(x, dtype=float).reshape(-1) for x in limits)
    else:
        upper = np.asarray(limits, dtype=float).reshape(-1)
        if np.any(upper < 0.0):
            raise ValueError(f"symmetric torque limits must be >= 0 [N m], got {upper}")
        lower = -upper
    if lower.size != tau.shape[1] or upper.size != tau.shape[1]:
        raise ValueError(
            f"limits have {upper.size} joints, tau_commanded has {tau.shape[1]} columns"
        )
    if np.any(lower > upper):
        raise ValueError(f"torque limits must have lower <= upper, got {lower} and {upper}")
    saturated = (tau < lower) | (tau > upper)
    return saturated.sum(axis=0).astype(int), int(np.count_nonzero(saturated.any(axis=1)))
