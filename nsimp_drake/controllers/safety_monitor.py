"""The safety monitor: a LeafSystem that stops the simulation at the first step that breaks a
bound (`control.safety`), and remembers why."""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import EventStatus, LeafSystem

from nsimp_drake.arms.dynamics import ArmDynamics
from nsimp_drake.control.safety import TRIP_KINDS, SafetyBounds, Trip, first_trip
from nsimp_drake.control.safety_kernel import clearly_safe

__all__ = ["SafetyMonitor"]

# The latched record in the discrete state: [tripped, kind index, joint, time, value, bound].
_RECORD_SIZE = 6


class SafetyMonitor(LeafSystem):
    """Checks every control step and requests termination at the first one that trips.

    At each period it reads the arm's true state, the commanded torque, the desired pose
    and (if connected) the external joint torque, evaluates `control.safety.first_trip`
    (after one compiled test, `control.safety_kernel.clearly_safe`, that passes the common
    step where every check holds with room to spare, on an arm with a model table),
    and on a trip latches the reason in its discrete state, sets `tripped` to 1 and
    returns `EventStatus.ReachedTermination`, which makes the Simulator stop at that step.
    The step's state and torque are the last samples the loggers have. A hold on hardware
    reads the same `tripped` output.

    .. pydrake_system::

        name: SafetyMonitor
        input_ports:
        - state
        - tau
        - X_WE_desired
        - tau_external (optional)
        output_ports:
        - tripped

    Ports: `state` [q; q̇] (2n) [rad, rad/s]; `tau` the command (n) [N m]; `X_WE_desired` an
    abstract RigidTransform; `tau_external` (n) [N m]. `tripped` (1) is 0, then 1 from the
    step that tripped on.
    """

    def __init__(self, dynamics: ArmDynamics, bounds: SafetyBounds, period_s: float,
                 joint_names: list[str]):
        super().__init__()
        self.n = dynamics.n
        self._dynamics = dynamics
        self._bounds = bounds
        self._joint_names = list(joint_names)
        self._state_port = self.DeclareVectorInputPort("state", 2 * self.n)
        self._tau_port = self.DeclareVectorInputPort("tau", self.n)
        self._X_port = self.DeclareAbstractInputPort("X_WE_desired",
                                                     AbstractValue.Make(RigidTransform()))
        self._tau_ext_port = self.DeclareVectorInputPort("tau_external", self.n)
        self._record = self.DeclareDiscreteState(_RECORD_SIZE)
        self._zeros = np.zeros(self.n)
        self._no_tau_ext = np.zeros(0)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._Check)
        self.DeclareVectorOutputPort(
            "tripped", 1, lambda context, out: out.SetAtIndex(
                0, context.get_discrete_state(self._record).GetAtIndex(0)),
            prerequisites_of_calc={self.xd_ticket()})

    def _Check(self, context, discrete_state) -> EventStatus:
        if context.get_discrete_state(self._record).GetAtIndex(0) > 0.0:
            return EventStatus.ReachedTermination(self, "tripped before")
        x = self._state_port.Eval(context)
        tau = self._tau_port.Eval(context)
        tau_ext = (self._tau_ext_port.Eval(context) if self._tau_ext_port.HasValue(context)
                   else None)
        p_WE_desired = self._X_port.Eval(context).translation()
        table = self._dynamics.tree
        if table is not None and clearly_safe(
                table, *self._bounds.box, x, tau, self._no_tau_ext if tau_ext is None else tau_ext,
                p_WE_desired, self._bounds.max_position_error_m):
            return EventStatus.DidNothing()
        q, v = x[: self.n], x[self.n:]
        error = np.inf
        if q.dot(self._zeros) == 0.0:  # every entry finite (NaN or ±inf give NaN)
            offset = p_WE_desired - self._dynamics.compiled_position(q)
            error = math.sqrt(offset.dot(offset))  # = np.linalg.norm, with less overhead
        trip = first_trip(q, v, tau, tau_ext, error, self._bounds)
        if trip is None:
            return EventStatus.DidNothing()
        discrete_state.get_mutable_vector(self._record).SetFromVector(
            [1.0, TRIP_KINDS.index(trip.kind), trip.joint, context.get_time(), trip.value,
             trip.bound])
        return EventStatus.ReachedTermination(self, trip.describe(self._joint_names))

    def trip(self, context) -> tuple[Trip, float] | None:
        """(the trip, its time [s]) latched in this system's `context`, or None."""
        record = context.get_discrete_state(self._record).value()
        if record[0] <= 0.0:
            return None
        return Trip(TRIP_KINDS[int(record[1])], int(record[2]), float(record[4]),
                    float(record[5])), float(record[3])

    def joint_name(self, joint: int) -> str | None:
        """The name of joint `joint` (velocity order), None for −1."""
        return self._joint_names[joint] if joint >= 0 else None

    def describe(self, trip: Trip) -> str:
        """`trip` in one line, with this arm's joint names."""
        return trip.describe(self._joint_names)
