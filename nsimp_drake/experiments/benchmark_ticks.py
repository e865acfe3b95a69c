"""What each kind of tick of the tick benchmark times, on the recorded states.

Every kind is timed through the system's own context, as the Simulator evaluates it in a
step: the output the plant reads, the system's periodic update (Drake caches it, as the
Simulator would use it) and the outputs the run logs. Inputs are fixed and states set
before the clock starts. The kinds:

- `law`: `NullSpaceImpedanceLaw.evaluate` alone, a plain function call, on arguments
  written just before the clock starts (`LawInput.fresh_copy`), as the other kinds' inputs
  are fixed in their contexts and as a run's ports have just computed them;
- `leaf`: our `NullSpaceImpedanceController` with its inputs fixed: `tau`, the estimator's
  periodic update and the logged `gamma`;
- `drake_inverse_dynamics`: Drake's C++ `InverseDynamicsController` on the same model
  plant, configured as the comparison's joint inverse-dynamics baseline (kp, kd of
  `JointInverseDynamicsConfig`, ki = 0 inside, reference acceleration), its inputs fixed
  (the estimated state, and a desired state and acceleration): its control output. It
  has no state and no logged output, so this is the whole of its tick. Like-for-like with
  `leaf`: one system, inputs fixed, through its context;
- `leaf_with_sources`: `leaf` in a diagram with the run's `PoseTrajectorySource` and the
  posture source, at the recorded time: what the controller's inputs cost on top;
- `joint_inverse_dynamics_diagram`: the comparison's whole joint inverse-dynamics
  controller (its reference `TrajectorySource`, the split, Drake's controller and the
  discrete integral) at the recorded time: `tau` and the integral's update.
  Like-for-like with `leaf_with_sources` (both include their reference's source);
- `floor`: the bare MultibodyPlant calls that give the law's model terms, with no
  arithmetic of ours: B, C q̇, g, J, J̇ q̇, X_WE at q; B and J at q ± h v̂; 2r bias terms
  when r > 1. The law's compiled step evaluates these terms itself, from the plant's
  table (`control.rigid_body_kernel`); the numpy law (r > 1, near singularities) calls
  the plant;
- `inverse_dynamics_floor`: the bare calls inside Drake's controller: set the state,
  the force elements' contribution (gravity), CalcInverseDynamics.

Both joint inverse-dynamics kinds track q_ref(t), a C¹ cubic through the recorded states.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable, MultibodyForces
from pydrake.systems.controllers import InverseDynamicsController
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from nsimp_drake.control.model_terms import linear_first
from nsimp_drake.controllers.configs import (
    JointInverseDynamicsConfig,
    JointReferenceConfig,
)
from nsimp_drake.controllers.joint_inverse_dynamics_controller import (
    make_joint_inverse_dynamics_controller,
)
from nsimp_drake.controllers.joint_reference import joint_reference_from_knots
from nsimp_drake.controllers.null_space_impedance_controller import (
    NullSpaceImpedanceController,
)
from nsimp_drake.experiments.benchmark_recording import LawInput, Recording
from nsimp_drake.experiments.diagram import LOGGED_CONTROLLER_OUTPUTS
from nsimp_drake.tasks.pose_trajectory_source import PoseTrajectorySource

__all__ = ["TICK_KINDS", "law_timer", "make_timers"]

TICK_KINDS = ("law", "leaf", "drake_inverse_dynamics", "leaf_with_sources",
              "joint_inverse_dynamics_diagram", "floor", "inverse_dynamics_floor")

Timer = Callable[[Callable[[], int]], list[int]]
_LOGGED = tuple(name for name in LOGGED_CONTROLLER_OUTPUTS if name != "tau")


def make_timers(recording: Recording) -> dict[str, Timer]:
    """{kind: timer} for every kind of `TICK_KINDS`; `timer(now)` is one pass [ns per state]."""
    law, inputs = recording.controller.law, recording.inputs
    reference = _joint_reference_through(inputs)
    return {"law": law_timer(law, inputs),
            "leaf": _leaf_timer(recording.controller, inputs),
            "drake_inverse_dynamics": _drake_timer(law.dynamics.plant, inputs, reference),
            "leaf_with_sources": _leaf_with_sources_timer(recording),
            "joint_inverse_dynamics_diagram": _joint_diagram_timer(law.dynamics.plant, inputs,
                                                                   reference),
            "floor": _floor_timer(law, inputs),
            "inverse_dynamics_floor": _inverse_dynamics_floor_timer(law.dynamics.plant, inputs)}


def law_timer(law, inputs: list[LawInput]) -> Timer:
    """The `law` kind's timer: `law.evaluate` on each input, its arguments freshly copied
    (`LawInput.fresh_copy`) before the clock starts."""
    return lambda now: [_timed(now, law.evaluate, *x.fresh_copy().arguments()) for x in inputs]


def _timed(now, function, *args) -> int:
    start = now()
    function(*args)
    return now() - start


def _joint_reference_through(inputs: list[LawInput]):
    times = np.array([x.t for x in inputs])
    q, v = np.array([x.q for x in inputs]), np.array([x.v for x in inputs])
    return joint_reference_from_knots(times, q, v, JointReferenceConfig())


def _fix_controller_inputs(controller, context, x: LawInput) -> None:
    ports = controller.GetInputPort
    ports("estimated_state").FixValue(context, np.concatenate((x.q, x.v)))
    ports("X_WE_desired").FixValue(context, x.reference.X_WEd)
    ports("V_WE_desired").FixValue(context, linear_first(x.reference.V_WEd))
    ports("A_WE_desired").FixValue(context, linear_first(x.reference.A_WEd))
    ports("q_desired").FixValue(context, x.reference.q_d)
    if x.tau_ext_measured is not None:
        ports("tau_external_measured").FixValue(context, x.tau_ext_measured)
    controller.set_state(context, x.estimator_state, x.tau_previous)


def _step_timer(system, context, outputs, prepare, inputs) -> Timer:
    """Per state: `prepare(x)`, then the clock runs over the outputs and the periodic update."""
    def run(now) -> list[int]:
        samples = []
        for x in inputs:
            prepare(x)
            start = now()
            outputs[0].Eval(context)
            system.EvalUniquePeriodicDiscreteUpdate(context)
            for port in outputs[1:]:
                port.Eval(context)
            samples.append(now() - start)
        return samples
    return run


def _leaf_timer(controller: NullSpaceImpedanceController, inputs: list[LawInput]) -> Timer:
    context = controller.CreateDefaultContext()
    outputs = [controller.GetOutputPort(name) for name in ("tau", *_LOGGED)]
    return _step_timer(controller, context, outputs,
                       lambda x: _fix_controller_inputs(controller, context, x), inputs)


def _leaf_with_sources_timer(recording: Recording) -> Timer:
    builder = DiagramBuilder()
    source = builder.AddSystem(PoseTrajectorySource(recording.trajectory))
    posture = builder.AddSystem(ConstantVectorSource(recording.q_d))
    controller = builder.AddSystem(NullSpaceImpedanceController(recording.controller.law,
                                                                recording.controller.period_s))
    for name in ("X_WE_desired", "V_WE_desired", "A_WE_desired"):
        builder.Connect(source.GetOutputPort(name), controller.GetInputPort(name))
    builder.Connect(posture.get_output_port(), controller.GetInputPort("q_desired"))
    for name in ("estimated_state", "tau_external_measured"):
        builder.ExportInput(controller.GetInputPort(name), name)
    for name in ("tau", *_LOGGED):
        builder.ExportOutput(controller.GetOutputPort(name), name)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    controller_context = controller.GetMyMutableContextFromRoot(context)
    state, tau_ext = (diagram.GetInputPort(name)
                      for name in ("estimated_state", "tau_external_measured"))

    def prepare(x: LawInput) -> None:
        context.SetTime(x.t)
        state.FixValue(context, np.concatenate((x.q, x.v)))
        if x.tau_ext_measured is not None:
            tau_ext.FixValue(context, x.tau_ext_measured)
        controller.set_state(controller_context, x.estimator_state, x.tau_previous)

    outputs = [diagram.GetOutputPort(name) for name in ("tau", *_LOGGED)]
    return _step_timer(diagram, context, outputs, prepare, recording.inputs)


def _drake_timer(plant, inputs: list[LawInput], reference) -> Timer:
    kp, _, kd = JointInverseDynamicsConfig().gains(plant.num_velocities())
    controller = InverseDynamicsController(plant, kp, np.zeros_like(kp), kd,
                                           has_reference_acceleration=True)
    context = controller.CreateDefaultContext()
    desired = [(np.concatenate((reference.q.value(x.t).ravel(), reference.q_dot.value(x.t).ravel())),
                reference.q_ddot.value(x.t).ravel()) for x in inputs]
    control = controller.get_output_port_control()

    def run(now) -> list[int]:
        samples = []
        for x, (desired_state, desired_acceleration) in zip(inputs, desired):
            controller.get_input_port_desired_state().FixValue(context, desired_state)
            controller.get_input_port_desired_acceleration().FixValue(context, desired_acceleration)
            controller.get_input_port_estimated_state().FixValue(context, np.concatenate((x.q, x.v)))
            samples.append(_timed(now, control.Eval, context))
        return samples
    return run


def _joint_diagram_timer(plant, inputs: list[LawInput], reference) -> Timer:
    controller = make_joint_inverse_dynamics_controller(JointInverseDynamicsConfig(), plant,
                                                        reference)
    context = controller.CreateDefaultContext()
    state = controller.GetInputPort("estimated_state")

    def prepare(x: LawInput) -> None:
        context.SetTime(x.t)
        state.FixValue(context, np.concatenate((x.q, x.v)))

    return _step_timer(controller, context, [controller.GetOutputPort("tau")], prepare, inputs)


def _floor_timer(law, inputs: list[LawInput], step: float = 1e-5) -> Timer:
    plant, frame_E = law.dynamics.plant, law.dynamics.frame_E
    world = plant.world_frame()
    context = plant.CreateDefaultContext()
    origin = np.zeros(3)
    kV = JacobianWrtVariable.kV
    prepared = []
    for x in inputs:
        offset = step * x.v / max(np.linalg.norm(x.v), 1e-300)
        # 2r bias terms at v ± w, as for C Z (the w do not change the cost).
        velocities = ([x.v + s * w for w in np.eye(law.n)[: law.r] for s in (1, -1)]
                      if law.r > 1 else [])
        prepared.append((np.concatenate((x.q, x.v)), (x.q + offset, x.q - offset), velocities))

    def run(now) -> list[int]:
        samples = []
        for state, points, velocities in prepared:
            start = now()
            plant.SetPositionsAndVelocities(context, state)
            plant.CalcMassMatrix(context)
            plant.CalcBiasTerm(context)
            plant.CalcGravityGeneralizedForces(context)
            plant.CalcJacobianSpatialVelocity(context, kV, frame_E, origin, world, world)
            plant.CalcBiasSpatialAcceleration(context, kV, frame_E, origin, world, world)
            frame_E.CalcPoseInWorld(context)
            for velocity in velocities:
                plant.SetVelocities(context, velocity)
                plant.CalcBiasTerm(context)
            for point in points:
                plant.SetPositions(context, point)
                plant.CalcMassMatrix(context)
                plant.CalcJacobianSpatialVelocity(context, kV, frame_E, origin, world, world)
            samples.append(now() - start)
        return samples
    return run


def _inverse_dynamics_floor_timer(plant, inputs: list[LawInput]) -> Timer:
    context = plant.CreateDefaultContext()
    forces = MultibodyForces(plant)
    prepared = [(np.concatenate((x.q, x.v)), np.zeros(plant.num_velocities())) for x in inputs]

    def run(now) -> list[int]:
        samples = []
        for state, acceleration in prepared:
            start = now()
            plant.SetPositionsAndVelocities(context, state)
            plant.CalcForceElementsContribution(context, forces)
            plant.CalcInverseDynamics(context, acceleration, forces)
            samples.append(now() - start)
        return samples
    return run
