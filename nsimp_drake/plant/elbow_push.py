"""A push on the elbow that a user triggers at run time (the `inspect` "Push elbow" button).

`ElbowPush` outputs, on the plant's `applied_spatial_force` port, a constant force
`force_W` at a point Bq of one link (the arm's elbow body and push point, as the
collision scenarios use) for `duration_s` seconds from `start_s`,
and nothing otherwise. All three are numeric parameters of the context, set by
`start(context, t, force_W, duration_s)` when the button is pressed, so a push can be
started between two `AdvanceTo` calls of a running simulation; `cancel` ends it.

Direction (`swivel_direction`): the normal of the plane through the origins of the
arm's shoulder, elbow and wrist bodies (`Arm.swivel_bodies`: for a 7-joint arm with a
spherical shoulder and wrist, the points where their axes meet and a point on the elbow
axis), taken at the moment of the press and then held fixed in W for the push. With the
hand held still, such an arm's self-motion swivels the elbow about the shoulder–wrist
line, so the elbow's null-space velocity is along exactly this normal: the push excites
the null space and, to first order, nothing else. (At the default postures the arm lies
in the x–z plane and the normal is world +y, the direction of `diagrams/collision.yaml`.)

.. pydrake_system::

    name: ElbowPush
    output_ports:
    - applied_spatial_force
    - force_W

`applied_spatial_force` is a list of ExternallyAppliedSpatialForce (empty while no push
acts); `force_W` (3) [N] is the force acting now (zero while none), for drawing and logs.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce, MultibodyPlant
from pydrake.systems.framework import BasicVector, Context, LeafSystem

__all__ = ["ElbowPush", "swivel_direction"]



def swivel_direction(plant: MultibodyPlant, plant_context: Context,
                     bodies: tuple[str, str, str]) -> np.ndarray:
    """Unit normal of the shoulder–elbow–wrist plane, (E − S) × (W − S) / |…|, in W.

    `bodies` are the (shoulder, elbow, wrist) body names (`Arm.swivel_bodies()`). Falls
    back to world +y when the arm is stretched (the three points nearly collinear).
    """
    S, E, W = (plant.EvalBodyPoseInWorld(plant_context, plant.GetBodyByName(name)).translation()
               for name in bodies)
    normal = np.cross(E - S, W - S)
    norm = float(np.linalg.norm(normal))
    scale = float(np.linalg.norm(E - S) * np.linalg.norm(W - S))
    if not norm > 1e-3 * scale:
        return np.array([0.0, 1.0, 0.0])
    return normal / norm


class ElbowPush(LeafSystem):
    """See the module docstring: a button-triggered constant force on one link of the plant,
    `body_name`, at `p_BoBq_B` [m] in its frame (the arm's elbow body and push point)."""

    def __init__(self, plant: MultibodyPlant, body_name: str, p_BoBq_B):
        super().__init__()
        if not plant.HasBodyNamed(body_name):
            raise ValueError(f"ElbowPush: {body_name!r} is not a body of the plant")
        self.body_name = body_name
        self.p_BoBq_B = np.asarray(p_BoBq_B, float).reshape(3)
        self._body_index = plant.GetBodyByName(body_name).index()
        # [start_s, duration_s]: no push until start() (start = −inf, duration 0).
        self._window_index = self.DeclareNumericParameter(BasicVector(np.array([-np.inf, 0.0])))
        self._force_index = self.DeclareNumericParameter(BasicVector(np.zeros(3)))
        time_and_parameters = {self.time_ticket(), self.all_parameters_ticket()}
        self.DeclareAbstractOutputPort(
            "applied_spatial_force", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._CalcSpatialForces, prerequisites_of_calc=time_and_parameters)
        self.DeclareVectorOutputPort("force_W", 3, self._CalcForce,
                                     prerequisites_of_calc=time_and_parameters)

    def start(self, context: Context, start_s: float, force_W, duration_s: float) -> None:
        """Pushes with `force_W` [N] (in W) on [start_s, start_s + duration_s) [s]."""
        force = np.asarray(force_W, float).reshape(3)
        if not np.all(np.isfinite(force)):
            raise ValueError(f"push force must be finite, got {force}")
        if not (np.isfinite(duration_s) and duration_s > 0.0):
            raise ValueError(f"push duration must be > 0 [s], got {duration_s}")
        context.get_mutable_numeric_parameter(self._window_index).SetFromVector([start_s, duration_s])
        context.get_mutable_numeric_parameter(self._force_index).SetFromVector(force)

    def cancel(self, context: Context) -> None:
        """Ends any push now."""
        context.get_mutable_numeric_parameter(self._window_index).SetFromVector([-np.inf, 0.0])
        context.get_mutable_numeric_parameter(self._force_index).SetFromVector(np.zeros(3))

    def window(self, context: Context) -> tuple[float, float]:
        """(start_s, end_s) of the last push (start −inf if none)."""
        start, duration = context.get_numeric_parameter(self._window_index).value()
        return float(start), float(start + duration)

    def is_active(self, context: Context, t: float | None = None) -> bool:
        """Whether the push acts at time t (default: the context's time)."""
        start, end = self.window(context)
        t = context.get_time() if t is None else t
        return start <= t < end

    def force(self, context: Context) -> np.ndarray:
        """The force of the last push [N] (acting or not)."""
        return context.get_numeric_parameter(self._force_index).value().copy()

    def _CalcSpatialForces(self, context: Context, output: AbstractValue) -> None:
        forces = []
        if self.is_active(context):
            force = ExternallyAppliedSpatialForce()
            force.body_index = self._body_index
            force.p_BoBq_B = self.p_BoBq_B
            force.F_Bq_W = SpatialForce(np.zeros(3), self.force(context))
            forces.append(force)
        output.set_value(forces)

    def _CalcForce(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self.force(context) if self.is_active(context) else np.zeros(3))
