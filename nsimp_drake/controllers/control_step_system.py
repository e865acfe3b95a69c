"""The ports every task-space controller shares, declared once.

A task-space controller here computes one *step* object per context (the torque and
the errors that go with it) in a cache entry, and exposes some of the step's fields as
vector output ports. `ControlStepSystem` declares the inputs they all read
(`estimated_state`, `X_WE_desired`, `V_WE_desired`, `q_desired`), the cache, the output
ports, and `p_WE`, and checks the measured state for NaN before a law sees it.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import BasicVector, Context, LeafSystem, ValueProducer

from nsimp_drake.control.model_terms import linear_first

__all__ = ["ControlStepSystem"]


class ControlStepSystem(LeafSystem):
    """Base of the controllers whose outputs are fields of one cached step (a dataclass).

    Subclasses call `_declare_step(calc, tickets)` once their own ports and state are
    declared, then `_declare_step_outputs({port name: size})`; the step must have those
    fields and a `p_WE` (E's position in the model, for the `p_WE` output [m]).

    Ports declared here: `estimated_state` [q; q̇] (2n) [rad, rad/s]; `X_WE_desired` an
    abstract RigidTransform; `V_WE_desired` Drake-ordered [ω; v] in W (6) [rad/s; m/s];
    `q_desired` the preferred posture (n) [rad].
    """

    def __init__(self, n: int, period_s: float):
        super().__init__()
        if not (np.isfinite(period_s) and period_s > 0.0):
            raise ValueError(f"controller period_s must be > 0 [s], got {period_s}")
        self.n = n
        self.period_s = period_s
        self._state_port = self.DeclareVectorInputPort("estimated_state", 2 * n)
        self._X_port = self.DeclareAbstractInputPort("X_WE_desired",
                                                     AbstractValue.Make(RigidTransform()))
        self._V_port = self.DeclareVectorInputPort("V_WE_desired", 6)
        self._q_d_port = self.DeclareVectorInputPort("q_desired", n)
        self._zeros = np.zeros(2 * n)
        self._step_cache = None

    def _declare_step(self, calc: Callable[[Context], object], tickets: set) -> None:
        """Caches `calc(context)`, recomputed when any of `tickets` changes."""
        def produce(context, value: AbstractValue) -> None:
            value.set_value(calc(context))

        self._step_cache = self.DeclareCacheEntry(
            "control step",
            ValueProducer(allocate=lambda: AbstractValue.Make(object()), calc=produce),
            tickets,
        )

    def _declare_step_outputs(self, sizes: dict[str, int]) -> None:
        """One vector output port per step field (name: size), then `p_WE` (3) [m]."""
        prerequisites = {self._step_cache.ticket()}
        for name, size in sizes.items():
            self.DeclareVectorOutputPort(name, size, self._make_output_calc(name),
                                         prerequisites_of_calc=prerequisites)
        self.DeclareVectorOutputPort(
            "p_WE", 3, lambda context, out: out.SetFromVector(self._step(context).p_WE),
            prerequisites_of_calc=prerequisites,
        )

    def _make_output_calc(self, field: str):
        def calc(context, output: BasicVector):
            output.SetFromVector(getattr(self._step(context), field))
        return calc

    def _step(self, context: Context):
        return self._step_cache.Eval(context)

    def _joint_state(self, context: Context) -> tuple[np.ndarray, np.ndarray]:
        """(q [rad], q̇ [rad/s]) from `estimated_state`; ValueError on NaN or inf."""
        x = self._state_port.Eval(context)
        # x · 0 is 0 when every entry is finite and NaN when one is NaN or ±inf: the same
        # test as np.isfinite(x).all(), a few times cheaper (it runs every tick).
        if not x.dot(self._zeros) == 0.0:
            raise ValueError(
                f"estimated_state holds NaN or inf at t = {context.get_time():.4f} s: {x}"
            )
        return x[: self.n], x[self.n:]

    def _desired_velocity(self, context: Context) -> np.ndarray:
        """V_WE_desired, linear first [ṗ_d; ω_d] [m/s; rad/s]."""
        return linear_first(self._V_port.Eval(context))
