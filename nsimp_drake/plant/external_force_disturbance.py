"""External forces on the simulated arm: collisions, null-space pushes and joint loads."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from nsimp_drake.arms.dynamics import ArmDynamics
from nsimp_drake.control.nullspace import NullSpaceBasis
from nsimp_drake.plant.disturbances import (
    Disturbance,
    ForcePulse,
    JointTorque,
    NullSpaceTorque,
    is_active,
)
from nsimp_drake.validation import FieldError, check_vector


def check_disturbances(plant_dynamics: ArmDynamics, disturbances: list[Disturbance], r: int
                       ) -> None:
    """Raises FieldError (at `disturbances[i]`) for a disturbance this arm cannot take: a
    vector of the wrong size (r null-space directions, n joints), or a force on a body
    welded to the world (the world itself, the base), which would do nothing."""
    plant, n = plant_dynamics.plant, plant_dynamics.n
    movable = [plant.get_body(index).name() for index in map(BodyIndex, range(plant.num_bodies()))
               if not plant.IsAnchored(plant.get_body(index))]
    for i, disturbance in enumerate(disturbances):
        path = f"disturbances[{i}]"  # the index in the scenario's list
        disturbance.validate(path)
        if isinstance(disturbance, NullSpaceTorque):
            check_vector(f"{path}.acceleration", disturbance.acceleration, r,
                         unit="rad/s², one per null-space direction")
        if isinstance(disturbance, JointTorque):
            check_vector(f"{path}.tau_ext", disturbance.tau_ext, n, unit="N m, one per joint")
        if isinstance(disturbance, ForcePulse) and disturbance.body not in movable:
            raise FieldError(f"{path}.body", "a body of the arm that can move: "
                             + ", ".join(movable), disturbance.body)


class ExternalForceDisturbance(LeafSystem):
    """Applies the scenario's disturbances to the plant and reports the true τ_ext.

    `plant_dynamics` must model the simulated plant itself (same bodies and inertias),
    since a null-space push `B Z w` uses its B and Z; `basis` is the null-space basis
    for that push (task size m = basis.m).

    .. pydrake_system::

        name: ExternalForceDisturbance
        input_ports:
        - state
        output_ports:
        - applied_spatial_force
        - applied_generalized_force
        - tau_ext

    `state` is the plant's [q; q̇]. `applied_spatial_force` (a list of
    ExternallyAppliedSpatialForce) and `applied_generalized_force` (n) [N m] go to the
    plant's ports of the same names. `tau_ext` (n) [N m] is the seed's external joint
    torque, `−Σ J_Bqᵀ F − τ_generalized`: what a perfect joint-torque sensor would give.
    """

    def __init__(self, plant_dynamics: ArmDynamics, disturbances: list[Disturbance],
                 basis: NullSpaceBasis):
        super().__init__()
        self._dynamics = plant_dynamics
        self._basis = basis
        self._disturbances = list(disturbances)
        # When each acts, [start, start + duration) [s]: outside all of them every output is
        # zero, without a look at each disturbance (the common case, at every step).
        self._windows = [(d.start_s, d.start_s + d.duration_s) for d in self._disturbances]
        n = plant_dynamics.n
        self._zeros = np.zeros(n)
        check_disturbances(plant_dynamics, self._disturbances, basis.r)
        self._state_port = self.DeclareVectorInputPort("state", 2 * n)
        self.DeclareAbstractOutputPort(
            "applied_spatial_force",
            lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._CalcSpatialForces,
        )
        # The pushes' and loads' generalized force, once a step for the two outputs that
        # read it (the plant's input and τ_ext).
        self._generalized_force_cache = self.DeclareCacheEntry(
            "generalized_force", ValueProducer(
                allocate=lambda: AbstractValue.Make(object()),
                calc=lambda context, value: value.set_value(self._generalized_force(context))),
            {self.time_ticket(), self._state_port.ticket()})
        self.DeclareVectorOutputPort("applied_generalized_force", n, self._CalcGeneralizedForce)
        self.DeclareVectorOutputPort("tau_ext", n, self._CalcTauExt)

    def disturbances(self) -> list[Disturbance]:
        """The disturbances, in scenario order."""
        return list(self._disturbances)

    def _any_active(self, context) -> bool:
        t = context.get_time()
        return any(start <= t < end for start, end in self._windows)

    def _active(self, context, kind) -> list:
        t = context.get_time()
        return [d for d in self._disturbances if isinstance(d, kind) and is_active(d, t)]

    def _q(self, context) -> np.ndarray:
        return self._state_port.Eval(context)[: self._dynamics.n]

    def _CalcSpatialForces(self, context, output: AbstractValue) -> None:
        if not self._any_active(context):
            output.set_value([])
            return
        forces = []
        plant = self._dynamics.plant
        for pulse in self._active(context, ForcePulse):
            force = ExternallyAppliedSpatialForce()
            force.body_index = plant.GetBodyByName(pulse.body).index()
            force.p_BoBq_B = np.asarray(pulse.p_BoBq_B, float)
            force.F_Bq_W = SpatialForce(np.zeros(3), np.asarray(pulse.force_W, float))
            forces.append(force)
        output.set_value(forces)

    def _generalized_force(self, context) -> np.ndarray:
        tau = np.zeros(self._dynamics.n)
        pushes = self._active(context, NullSpaceTorque)
        if pushes:
            q = self._q(context)
            B = self._dynamics.mass_matrix(q)
            Z = self._basis(self._dynamics.jacobian(q)[: self._basis.m])
            t = context.get_time()
            for push in pushes:
                tau += B @ Z @ (push.profile(t) * np.asarray(push.acceleration, float))
        for load in self._active(context, JointTorque):
            tau -= np.asarray(load.tau_ext, float)
        return tau

    def _CalcGeneralizedForce(self, context, output: BasicVector) -> None:
        output.SetFromVector(self._generalized_force_cache.Eval(context)
                             if self._any_active(context) else self._zeros)

    def _CalcTauExt(self, context, output: BasicVector) -> None:
        if not self._any_active(context):
            output.SetFromVector(self._zeros)
            return
        tau_ext = -self._generalized_force_cache.Eval(context)
        pulses = self._active(context, ForcePulse)
        if pulses:
            q = self._q(context)
            plant = self._dynamics.plant
            for pulse in pulses:
                frame = plant.GetBodyByName(pulse.body).body_frame()
                J = self._dynamics.point_jacobian(q, frame, pulse.p_BoBq_B)
                tau_ext -= J.T @ np.asarray(pulse.force_W, float)
        output.SetFromVector(tau_ext)
