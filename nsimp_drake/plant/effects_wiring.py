"""Inserts every enabled plant effect into a closed-loop diagram under construction.

Contract for the diagram builder
--------------------------------
Before `plant.Finalize()` (the simulated plant, and its standalone copy for
`ArmDynamics`; never the controller's model):

    instance, mass_factors = add_arm_with_perturbed_masses(plant, effects.mass_perturbation,
                                                           arm=arm)
    # ... in place of arm.add_to(plant); then frame E and the payload as before.

After Finalize, once the plant, the controller and the disturbance are in the builder,
and INSTEAD of connecting the three links below yourself:

    effects_handles = apply_plant_effects(
        builder, plant, effects,
        controller_state_port=controller.GetInputPort("estimated_state"),
        plant_state_port=plant.get_state_output_port(),
        commanded_tau_port=controller.GetOutputPort("tau"),
        period_s=scenario.controller.period_s)
    builder.Connect(disturbance.GetOutputPort("applied_generalized_force"),
                    effects_handles.generalized_force_input)

`apply_plant_effects` makes exactly these connections:

1. `plant_state_port` ─▶ [noise] ─▶ `controller_state_port`
   (`effects_handles.measured_state` is what the controller reads; it IS
   `plant_state_port` when noise is off).
2. `commanded_tau_port` ─▶ [delay] ─▶ [saturation] ─▶ `plant.get_actuation_input_port()`
   (`effects_handles.applied_tau` is what the plant receives; it IS
   `commanded_tau_port` when delay and limits are off).
3. With friction on: `plant_state_port` ─▶ JointFriction ─▶ Adder input 0, and
   Adder ─▶ `plant.get_applied_generalized_force_input_port()`;
   `effects_handles.generalized_force_input` is Adder input 1. With friction off it
   is the plant's `applied_generalized_force` input itself. Either way, connect the
   disturbance's `applied_generalized_force` to it (or, if nothing else applies a
   generalized force, a zero `ConstantVectorSource`): an unconnected Adder input is
   an error at simulation time.

It does not touch anything else: the disturbance keeps reading the TRUE plant state
(`plant_state_port`), the applied spatial forces are unchanged, and the controller's
other inputs are yours. With torque limits off, it removes the plant's own effort
limits (a discrete MultibodyPlant clamps its actuation input to them otherwise); with
them on, it keeps them and adds the explicit `Saturation`.

After building, for each new root context (e.g. `simulator.get_mutable_context()`),
before `simulator.Initialize()`:

    seed_noise(diagram, context, effects.noise)     # no-op when noise is off

Logging and counting: log `effects_handles.applied_tau` at the control period; the
value logged at t_k is the torque the plant's update at t_k uses (the same holds for
`measured_state` and the controller). Count saturation from the COMMANDED torque log
(the controller's `tau`), `count_saturated_steps(tau_log, effects_handles.effort_limits)`.
`effort_limits` are the model's limits whether or not saturation is on, so with limits
off the count says how often the command WOULD have saturated.

Timing: the plant must be discrete with `MultibodyPlantConfig(use_sampled_output_ports=False)`
and time step = `period_s` (as diagram.py builds it). The plant's update at t_k then
uses τ computed from the state at t_k without delay, and τ from t_(k−steps) with it;
the delay's buffer starts at zero (the first `steps` periods apply zero torque).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Optional

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder, InputPort, OutputPort
from pydrake.systems.primitives import Adder, DiscreteTimeDelay, RandomSource

from nsimp_drake.plant.effects_config import PlantEffectsConfig
from nsimp_drake.plant.joint_friction import JointFriction
from nsimp_drake.plant.measurement_noise import NOISE_SOURCE_NAME, add_state_noise
from nsimp_drake.plant.torque_saturation import (
    add_torque_limits,
    effort_limits,
    remove_plant_effort_limits,
)

TORQUE_DELAY_NAME = "torque_delay"
JOINT_FRICTION_NAME = "joint_friction"
GENERALIZED_FORCE_SUM_NAME = "applied_generalized_force_sum"


@dataclass
class EffectHandles:
    """What `apply_plant_effects` built, for the diagram builder and the loggers."""

    # The measured state [q; q̇] (2n) the controller reads; the plant's state when noise is off.
    measured_state: OutputPort
    # The torque [N m] (n) at the plant's actuation input; the command when delay and limits are off.
    applied_tau: OutputPort
    # Where the disturbance's applied_generalized_force (n) [N m] must be connected.
    generalized_force_input: InputPort
    # The friction torque [N m] (n) applied to the plant, or None when friction is off.
    friction_torque: Optional[OutputPort]
    # The model's effort limits [N m] (n,), symmetric magnitudes, for count_saturated_steps.
    effort_limits: np.ndarray
    # The noise source (seed it with measurement_noise.seed_noise), or None when noise is off.
    noise_source: Optional[RandomSource]
    # A copy of the effects this diagram was built with.
    effects: PlantEffectsConfig


def apply_plant_effects(builder: DiagramBuilder, plant: MultibodyPlant, effects: PlantEffectsConfig,
                        controller_state_port: InputPort, plant_state_port: OutputPort,
                        commanded_tau_port: OutputPort, period_s: float) -> EffectHandles:
    """Connects plant → controller and controller → plant through the enabled effects.

    See the module docstring for the exact contract. `plant` is the finalized simulated
    plant (all of whose velocities are actuated joints, in actuation order, as
    `arms.arm.Arm.check_structure` ensures); `period_s` [s] is the control period, used by the delay and the noise.
    Raises ValueError for an invalid `effects` or mismatched port sizes.
    """
    n = plant.num_velocities()
    effects.validate(n)
    if not (np.isfinite(period_s) and period_s > 0.0):
        raise ValueError(f"period_s must be > 0 [s], got {period_s}")
    if plant.num_actuated_dofs() != n:
        raise ValueError(f"every joint must be actuated: {plant.num_actuated_dofs()} actuators, {n} velocities")
    for name, port, size in (("controller_state_port", controller_state_port, 2 * n),
                             ("plant_state_port", plant_state_port, 2 * n),
                             ("commanded_tau_port", commanded_tau_port, n)):
        if port.size() != size:
            raise ValueError(f"{name} must have size {size}, got {port.size()}")

    lower, upper = effort_limits(plant)
    if not np.allclose(lower, -upper):
        raise ValueError(f"the plant's effort limits must be symmetric, got {lower} and {upper} [N m]")
    model_limits = upper.copy()

    # (a) measurement noise, plant state -> controller.
    measured_state = add_state_noise(builder, plant_state_port, effects.noise, period_s)
    builder.Connect(measured_state, controller_state_port)
    noise_source = (builder.GetSubsystemByName(NOISE_SOURCE_NAME) if effects.noise.enabled else None)

    # (b) delay and (c) saturation, controller torque -> plant.
    tau = commanded_tau_port
    if effects.delay.enabled:
        # DiscreteTimeDelay(h, t) holds t + 1 samples (x_{k+1} = [x_k[1:], u_k], y_k = x_k[0]):
        # it delays by t periods relative to a zero-order hold, i.e. by t + 1 periods for a
        # discrete plant that already samples its input at the same instants. So `steps`
        # periods of delay for the plant is t = steps − 1 (checked by the tests).
        delay = builder.AddNamedSystem(TORQUE_DELAY_NAME,
                                       DiscreteTimeDelay(period_s, int(effects.delay.steps) - 1, n))
        builder.Connect(tau, delay.get_input_port())
        tau = delay.get_output_port()
    if effects.torque_limits.enabled:
        tau = add_torque_limits(builder, plant, tau)
    else:
        remove_plant_effort_limits(plant)
    builder.Connect(tau, plant.get_actuation_input_port())

    # (d) friction, summed with the disturbance's generalized force.
    friction_port = None
    generalized_force_input = plant.get_applied_generalized_force_input_port()
    if effects.friction.enabled:
        friction = builder.AddNamedSystem(JOINT_FRICTION_NAME, JointFriction(effects.friction, n))
        total = builder.AddNamedSystem(GENERALIZED_FORCE_SUM_NAME, Adder(2, n))
        builder.Connect(plant_state_port, friction.GetInputPort("state"))
        builder.Connect(friction.GetOutputPort("generalized_force"), total.get_input_port(0))
        builder.Connect(total.get_output_port(), plant.get_applied_generalized_force_input_port())
        friction_port = friction.GetOutputPort("generalized_force")
        generalized_force_input = total.get_input_port(1)

    return EffectHandles(
        measured_state=measured_state,
        applied_tau=tau,
        generalized_force_input=generalized_force_input,
        friction_torque=friction_port,
        effort_limits=model_limits,
        noise_source=noise_source,
        effects=copy.deepcopy(effects),
    )
