"""What a perfect joint-torque sensor would report as τ_ext, relative to a controller's model."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from nsimp_drake.arms.dynamics import ArmDynamics


def lumped_external_torque(model: ArmDynamics, q: np.ndarray, v: np.ndarray, v_next: np.ndarray,
                           tau: np.ndarray, period_s: float) -> np.ndarray:
    """τ_ext [N m] that makes the model's step `B̂ (v_next − v)/h + Ĉ v + ĝ = τ − τ_ext` hold.

    It lumps everything the model does not know: disturbances, an unknown payload, mass
    errors, friction. (Drake's discrete plant takes exactly such a step, so with a perfect
    model this is the true external torque.)
    """
    B, Cv, g, *_ = model.compiled_terms(q, v)
    return tau - B @ (v_next - v) / period_s - Cv - g


class ExternalTorqueSensor(LeafSystem):
    """Reports, at each control step, the lumped τ_ext of the previous step (one sample late).

    It reads the plant's true state and the torque that reached the plant, and compares
    the velocity change with what the controller's `model` predicts. This is "the true
    τ_ext" in the seed's model equation, which the `measured` and `literal` estimators need.

    .. pydrake_system::

        name: ExternalTorqueSensor
        input_ports:
        - state
        - tau_applied
        output_ports:
        - tau_ext

    `state` is [q; q̇] (2n) [rad, rad/s], `tau_applied` (n) [N m], `tau_ext` (n) [N m],
    zero until two samples have been seen.
    """

    def __init__(self, model: ArmDynamics, period_s: float):
        super().__init__()
        self._model = model
        self._period_s = period_s
        n = model.n
        self._n = n
        self._state_port = self.DeclareVectorInputPort("state", 2 * n)
        self._tau_port = self.DeclareVectorInputPort("tau_applied", n)
        # [q_prev, v_prev, tau_prev, has_previous]
        self._previous = self.DeclareDiscreteState(3 * n + 1)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._Remember)
        self.DeclareVectorOutputPort(
            "tau_ext", n, self._CalcTauExt,
            prerequisites_of_calc={self._state_port.ticket(), self.xd_ticket()},
        )

    def _Remember(self, context, discrete_state) -> None:
        x = self._state_port.Eval(context)
        discrete_state.set_value(np.concatenate((x, self._tau_port.Eval(context), [1.0])))

    def _CalcTauExt(self, context, output: BasicVector) -> None:
        n = self._n
        previous = context.get_discrete_state_vector().value()
        if previous[-1] == 0.0:
            output.SetFromVector(np.zeros(n))
            return
        v_now = self._state_port.Eval(context)[n:]
        output.SetFromVector(lumped_external_torque(
            self._model, previous[:n], previous[n:2 * n], v_now, previous[2 * n:3 * n], self._period_s))
