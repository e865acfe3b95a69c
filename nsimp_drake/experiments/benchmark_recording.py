"""The states a tick benchmark replays: our controller's inputs along a closed-loop run."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform

from nsimp_drake.control.law import NullSpaceImpedanceLaw, TaskReference
from nsimp_drake.controllers.null_space_impedance_controller import (
    NullSpaceImpedanceController,
)
from nsimp_drake.experiments.diagram import make_diagram
from nsimp_drake.experiments.scenario import Scenario
from nsimp_drake.experiments.simulation import make_simulator

__all__ = ["LawInput", "Recording", "record_law_inputs"]


@dataclass(frozen=True)
class LawInput:
    """The arguments of one `NullSpaceImpedanceLaw.evaluate` call (units as there), at t [s]."""

    t: float
    q: np.ndarray
    v: np.ndarray
    reference: TaskReference
    estimator_state: np.ndarray
    tau_ext_measured: np.ndarray | None
    K_q: np.ndarray | None
    D_q: np.ndarray | None
    tau_previous: np.ndarray | None = None  # the last command, for the torque-rate limit

    def fresh_copy(self) -> LawInput:
        """The same arguments in newly written arrays: what a tick's inputs are in a run (the
        ports' values were just computed, so they are in the cache), and how the benchmark
        sets them before its clock starts, as it fixes the systems' inputs in their contexts."""
        def copy(x):
            return None if x is None else np.array(x, float)
        reference = TaskReference(RigidTransform(self.reference.X_WEd), copy(self.reference.V_WEd),
                                  copy(self.reference.A_WEd), copy(self.reference.q_d))
        return LawInput(self.t, copy(self.q), copy(self.v), reference, copy(self.estimator_state),
                        copy(self.tau_ext_measured), copy(self.K_q), copy(self.D_q),
                        copy(self.tau_previous))

    def arguments(self) -> tuple:
        """`NullSpaceImpedanceLaw.evaluate`'s arguments, in its order."""
        return (self.q, self.v, self.reference, self.estimator_state, self.tau_ext_measured,
                self.K_q, self.D_q, self.tau_previous)

    def evaluate(self, law: NullSpaceImpedanceLaw):
        """`law.evaluate` on these arguments (`tau_previous` only when there is one, so that a
        law without the torque-rate limit, such as the tests' frozen reference, takes them)."""
        previous = {} if self.tau_previous is None else {"tau_previous": self.tau_previous}
        return law.evaluate(self.q, self.v, self.reference, self.estimator_state,
                            self.tau_ext_measured, K_q=self.K_q, D_q=self.D_q, **previous)


@dataclass(frozen=True)
class Recording:
    """What `record_law_inputs` keeps of a run: the inputs, the run's controller (its law is
    `controller.law`), the desired-pose trajectory and the preferred posture q_d [rad]."""

    inputs: list[LawInput]
    controller: NullSpaceImpedanceController
    trajectory: object
    q_d: np.ndarray


def record_law_inputs(scenario: Scenario, every: int = 1) -> Recording:
    """Simulates `scenario` (a null-space impedance controller) and records every `every`-th tick."""
    diagram, handles = make_diagram(scenario)
    controller = handles.controller
    if not isinstance(controller, NullSpaceImpedanceController):
        raise ValueError(f"scenario {scenario.name!r} does not run the null-space impedance law")
    law = controller.law
    evaluate = law.evaluate
    recorded = []

    def recording_evaluate(q, v, reference, estimator_state, tau_ext_measured=None, K_q=None,
                           D_q=None, tau_previous=None):
        # One evaluation per tick (the cache serves the update and the outputs).
        t = len(recorded) * controller.period_s
        # Copies: an input port's value may live in memory the diagram reuses or frees.
        recorded.append(LawInput(t, q, v, reference, estimator_state, tau_ext_measured, K_q, D_q,
                                 tau_previous).fresh_copy())
        return evaluate(q, v, reference, estimator_state, tau_ext_measured, K_q=K_q, D_q=D_q,
                        tau_previous=tau_previous)

    law.evaluate = recording_evaluate  # shadows the method on this instance only
    try:
        simulator = make_simulator(scenario, diagram, handles)
        simulator.Initialize()
        simulator.AdvanceTo(scenario.duration_s)
    finally:
        del law.evaluate
    return Recording(recorded[::every], controller, handles.trajectory_source.trajectory(),
                     scenario.preferred_posture())
