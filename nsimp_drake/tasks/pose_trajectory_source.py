"""A Drake source system that outputs a desired end-effector pose trajectory."""

from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import BasicVector, Context, LeafSystem, ValueProducer

from nsimp_drake.tasks.trajectories import WaypointPoseTrajectory

__all__ = ["PoseTrajectorySource"]


class PoseTrajectorySource(LeafSystem):
    """Outputs the desired pose of E, with its velocity and acceleration, at the context time.

    .. pydrake_system::

        name: PoseTrajectorySource
        output_ports:
        - X_WE_desired
        - V_WE_desired
        - A_WE_desired
        - p_WE_desired

    Output ports (all in world frame W, evaluated from
    ``trajectory.sample(context.get_time())``):

    * ``X_WE_desired``: abstract ``RigidTransform``, the desired pose of E [m].
    * ``V_WE_desired``: 6-vector [w_WE (rad/s); v_WE (m/s)] (Drake spatial ordering).
    * ``A_WE_desired``: 6-vector [alpha_WE (rad/s^2); a_WE (m/s^2)], d/dt of V_WE_desired.
    * ``p_WE_desired``: 3-vector, desired position of E [m] (for logging and drawing).

    The system has no inputs and no state. Its outputs depend only on time, and the
    trajectory is sampled once per time (a cache entry that every port reads).
    """

    def __init__(self, trajectory: WaypointPoseTrajectory):
        """Wrap ``trajectory``. The object is shared, not copied, and must not be changed."""
        super().__init__()
        self._trajectory = trajectory
        self._sample = self.DeclareCacheEntry(
            "sample",
            ValueProducer(allocate=lambda: AbstractValue.Make(object()), calc=self._CalcSample),
            {self.time_ticket()},
        )
        from_sample = {self._sample.ticket()}
        self.DeclareAbstractOutputPort(
            "X_WE_desired",
            lambda: AbstractValue.Make(RigidTransform()),
            self._CalcX,
            prerequisites_of_calc=from_sample,
        )
        self.DeclareVectorOutputPort(
            "V_WE_desired", 6, self._CalcV, prerequisites_of_calc=from_sample
        )
        self.DeclareVectorOutputPort(
            "A_WE_desired", 6, self._CalcA, prerequisites_of_calc=from_sample
        )
        self.DeclareVectorOutputPort(
            "p_WE_desired", 3, self._CalcP, prerequisites_of_calc=from_sample
        )

    def trajectory(self) -> WaypointPoseTrajectory:
        """The wrapped trajectory."""
        return self._trajectory

    def _CalcSample(self, context: Context, value: AbstractValue) -> None:
        value.set_value(self._trajectory.sample(context.get_time()))

    def _CalcX(self, context: Context, output: AbstractValue) -> None:
        sample = self._sample.Eval(context)
        output.set_value(RigidTransform(sample.R_WE, sample.p_WE))

    def _CalcV(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self._sample.Eval(context).V_WE)

    def _CalcA(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self._sample.Eval(context).A_WE)

    def _CalcP(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self._sample.Eval(context).p_WE)
