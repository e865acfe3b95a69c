"""The null-space impedance controller as a discrete Drake LeafSystem."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector

from nsimp_drake.control.law import (
    ESTIMATORS_NEEDING_TAU_EXT,
    ControlStep,
    NullSpaceImpedanceLaw,
    TaskReference,
)
from nsimp_drake.control.limits import LIMIT_NAMES
from nsimp_drake.control.model_terms import linear_first
from nsimp_drake.controllers.control_step_system import ControlStepSystem
from nsimp_drake.validation import check_vector


class NullSpaceImpedanceController(ControlStepSystem):
    """Task-space pose tracking with null-space impedance (DESIGN.md §2), at a fixed period.

    The controller owns its model (inside `law`), which may differ from the simulated
    plant. Its estimator state advances once per `period_s`; the torque is computed
    from the current inputs and that state, so with a plant stepping at the same
    period it acts with no added delay. The same discrete state (one vector [s; τ_prev],
    2n, one read and one write per tick) holds the last command, for the law's torque-rate
    limit; it is NaN until the first update, so the first command is not rate limited (the
    arm starts from rest holding itself up). `set_state` sets both.

    .. pydrake_system::

        name: NullSpaceImpedanceController
        input_ports:
        - estimated_state
        - X_WE_desired
        - V_WE_desired
        - A_WE_desired
        - q_desired
        - tau_external_measured (optional)
        output_ports:
        - tau
        - gamma
        - e_t
        - e_v
        - nu
        - limit_activity
        - sigma
        - p_WE

    Ports: `estimated_state` is [q; q̇] (2n) [rad, rad/s]; `X_WE_desired` an abstract
    RigidTransform; `V_WE_desired` and `A_WE_desired` are Drake-ordered [ω; v] and [α; a]
    in W; `q_desired` the preferred posture (n) [rad]; `tau_external_measured` (n) [N m]
    is read only by the `measured` and `literal` estimators. Outputs: `tau` [N m], the
    estimate `gamma` [N m], the task errors `e_t` [m; rad] and `e_v` [m/s; rad/s] (linear
    first, size m), the null-space velocity `nu` (r), `limit_activity` (4) [N m], how much
    each limit of `control.limits.LIMIT_NAMES` acted in this step, `sigma` (1), σ_min(J B^-1/2)
    (`control.singularity`; inf without the damping), and `p_WE` [m] in the model.

    Parameters: the diagonals of K_q and D_q (see `set_nullspace_gains`).
    """

    def __init__(self, law: NullSpaceImpedanceLaw, period_s: float = 1e-3):
        super().__init__(law.n, period_s)
        self.law = law
        n, m, r = law.n, law.m, law.r
        self._joint_zeros = np.zeros(n)
        self._A_port = self.DeclareVectorInputPort("A_WE_desired", 6)
        self._tau_ext_port = self.DeclareVectorInputPort("tau_external_measured", n)

        # The null-space stiffness and damping diagonals are a parameter [K_q; D_q] (2n), so
        # that a user can change them in a running simulation (e.g. from Meshcat sliders).
        self._gains_index = self.DeclareNumericParameter(BasicVector(np.concatenate(
            (np.diag(law.gains.K_q), np.diag(law.gains.D_q)))))
        # [s; τ_prev], τ_prev NaN until the first update: the first command is not rate limited.
        self._state_index = self.DeclareDiscreteState(
            np.concatenate((np.zeros(n), np.full(n, np.nan))))
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._UpdateEstimator)
        self.DeclareInitializationDiscreteUpdateEvent(self._InitializeEstimator)

        self._declare_step(self._CalcStep, {self.all_input_ports_ticket(), self.xd_ticket(),
                                            self.all_parameters_ticket()})
        self._declare_step_outputs({"tau": n, "gamma": n, "e_t": m, "e_v": m, "nu": r,
                                    "limit_activity": len(LIMIT_NAMES)})
        self.DeclareVectorOutputPort(
            "sigma", 1, lambda context, out: out.SetAtIndex(0, self._step(context).sigma),
            prerequisites_of_calc={self._step_cache.ticket()})

    def _CalcStep(self, context) -> ControlStep:
        q, v = self._joint_state(context)
        reference = TaskReference(
            X_WEd=self._X_port.Eval(context),
            V_WEd=self._desired_velocity(context),
            A_WEd=linear_first(self._A_port.Eval(context)),
            q_d=self._q_d_port.Eval(context),
        )
        tau_ext = None
        if self.law.estimator in ESTIMATORS_NEEDING_TAU_EXT:
            if not self._tau_ext_port.HasValue(context):
                raise RuntimeError(
                    f"estimator {self.law.estimator!r} needs the tau_external_measured input port connected"
                )
            tau_ext = self._tau_ext_port.Eval(context)
        n = self.n
        state = context.get_discrete_state(self._state_index).value()
        tau_previous = state[n:]
        gains = context.get_numeric_parameter(self._gains_index).value()
        return self.law.evaluate(
            q, v, reference, state[:n], tau_ext, K_q=gains[:n], D_q=gains[n:],
            # NaN until the first update (x · 0 is 0 only when every entry is finite).
            tau_previous=tau_previous if tau_previous.dot(self._joint_zeros) == 0.0 else None,
        )

    def set_nullspace_gains(self, context, K_q: np.ndarray, D_q: np.ndarray) -> None:
        """Sets the diagonals of K_q [N m/rad] and D_q [N m s/rad] in this system's `context`.

        Raises FieldError unless both have n finite, positive entries.
        """
        K_q = check_vector("K_q", np.asarray(K_q, float), self.n, 0.0, low_open=True, unit="N m/rad")
        D_q = check_vector("D_q", np.asarray(D_q, float), self.n, 0.0, low_open=True,
                           unit="N m s/rad")
        context.get_mutable_numeric_parameter(self._gains_index).SetFromVector(
            np.concatenate((K_q, D_q)))

    def set_state(self, context, estimator_state: np.ndarray,
                  tau_previous: np.ndarray | None = None) -> None:
        """Sets the estimator's state s (n) and the last command [N m] (n; None: none yet,
        so that the next command is not rate limited) in this system's `context`."""
        previous = np.full(self.n, np.nan) if tau_previous is None else tau_previous
        context.SetDiscreteState(self._state_index, np.concatenate((estimator_state, previous)))

    def _UpdateEstimator(self, context, discrete_state) -> None:
        step = self._step(context)
        # Drake hands the update the current state [s; τ_prev]: s advances in place.
        state = discrete_state.get_mutable_vector(self._state_index).get_mutable_value()
        state[: self.n] += self.period_s * step.estimator_rate
        state[self.n:] = step.tau

    def _InitializeEstimator(self, context, discrete_state) -> None:
        q, v = self._joint_state(context)
        discrete_state.get_mutable_vector(self._state_index).SetFromVector(np.concatenate(
            (self.law.initial_estimator_state(q, v), np.full(self.n, np.nan))))
