"""Joint friction of the simulated plant: the model as a function, and as a Drake LeafSystem."""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from nsimp_drake.plant.effects_config import FrictionConfig

__all__ = ["JointFriction", "friction_torque"]


def friction_torque(v: np.ndarray, config: FrictionConfig) -> np.ndarray:
    """τ_f = −(f_v q̇ + f_c tanh(q̇ / v_s)) [N m] per joint, for joint velocities `v` [rad/s].

    Evaluates the model whatever `config.enabled` says (enabling is a wiring decision).
    `v` may be (n,) or (k, n); the result has its shape. The torque opposes the motion,
    is odd and smooth in v, has slope −(f_v + f_c / v_s) at rest and tends to
    −(f_v v + f_c sign v) for |v| ≫ v_s.
    """
    v = np.asarray(v, dtype=float)
    viscous = np.asarray(config.viscous, dtype=float)
    coulomb = np.asarray(config.coulomb, dtype=float)
    if v.shape[-1] != viscous.size or coulomb.size != viscous.size:
        raise ValueError(
            f"friction_torque: v has {v.shape[-1]} joints, friction.viscous {viscous.size} and "
            f"friction.coulomb {coulomb.size}"
        )
    return -(viscous * v + coulomb * np.tanh(v / config.smoothing_velocity))


class JointFriction(LeafSystem):
    """Viscous plus smoothed Coulomb friction, τ_f = −(f_v q̇ + f_c tanh(q̇ / v_s)), per joint.

    .. pydrake_system::

        name: JointFriction
        input_ports:
        - state
        output_ports:
        - generalized_force

    `state` is the plant's [q; q̇] (2n) [rad, rad/s]; only q̇ is read.
    `generalized_force` (n) [N m] is the friction torque, for the plant's
    `applied_generalized_force` input (summed there with any other applied force).
    The output has direct feedthrough from `state`; the plant's state output does not
    depend on its inputs, so the loop plant → friction → plant has no algebraic loop.
    The friction is stateless and applied explicitly by a discrete plant: see
    `plant_effects` for the step-size condition the default numbers satisfy.
    """

    def __init__(self, config: FrictionConfig, num_joints: int):
        super().__init__()
        config.validate(num_joints)
        if not (config.viscous and config.coulomb):
            raise ValueError("JointFriction needs friction.viscous and friction.coulomb (empty "
                             "lists stand for the arm's estimates: use the resolved scenario)")
        self._config = copy.deepcopy(config)
        # The coefficients as arrays once, not converted from lists at every tick.
        self._coefficients = dataclasses.replace(
            self._config, viscous=np.asarray(config.viscous, float),
            coulomb=np.asarray(config.coulomb, float))
        self._n = num_joints
        self._state_port = self.DeclareVectorInputPort("state", 2 * num_joints)
        self.DeclareVectorOutputPort(
            "generalized_force", num_joints, self._CalcGeneralizedForce,
            prerequisites_of_calc={self.input_port_ticket(self._state_port.get_index())},
        )

    def config(self) -> FrictionConfig:
        """A copy of the friction parameters."""
        return copy.deepcopy(self._config)

    def _CalcGeneralizedForce(self, context, output: BasicVector) -> None:
        v = np.asarray(self._state_port.Eval(context))[self._n:]
        output.SetFromVector(friction_torque(v, self._coefficients))
