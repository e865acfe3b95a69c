"""Builds the closed-loop Drake diagram that a Scenario describes (on its resolved copy:
see `Scenario.resolved`)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer, MeshcatVisualizerParams, Role
from pydrake.math import RigidTransform
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    ExternallyAppliedSpatialForceMultiplexer,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import Frame
from pydrake.systems.framework import Diagram, DiagramBuilder, OutputPort, System
from pydrake.systems.primitives import (
    ConstantVectorSource,
    LogVectorOutput,
    VectorLogSink,
)

from nsimp_drake.arms.dynamics import ArmDynamics
from nsimp_drake.arms.model_file import (
    add_end_effector_frame,
    add_flange_payload,
    make_arm_model_plant,
)
from nsimp_drake.control.law import ESTIMATORS_NEEDING_TAU_EXT, NullSpaceImpedanceLaw
from nsimp_drake.control.nullspace import NullSpaceBasis
from nsimp_drake.controllers.cartesian_impedance_controller import (
    CartesianImpedanceController,
)
from nsimp_drake.controllers.configs import (
    CartesianImpedanceConfig,
    JointInverseDynamicsConfig,
    JointPidConfig,
    JointReferenceConfig,
    NullSpaceImpedanceConfig,
    task_dimension,
)
from nsimp_drake.controllers.joint_inverse_dynamics_controller import (
    make_joint_inverse_dynamics_controller,
)
from nsimp_drake.controllers.joint_pid_controller import make_joint_pid_controller
from nsimp_drake.controllers.null_space_impedance_controller import (
    NullSpaceImpedanceController,
)
from nsimp_drake.controllers.safety_monitor import SafetyMonitor
from nsimp_drake.experiments.joint_reference_cache import joint_reference
from nsimp_drake.experiments.scenario import Scenario
from nsimp_drake.plant.effects_wiring import EffectHandles, apply_plant_effects
from nsimp_drake.plant.external_force_disturbance import (
    ExternalForceDisturbance,
    check_disturbances,
)
from nsimp_drake.plant.external_torque_sensor import ExternalTorqueSensor
from nsimp_drake.plant.mass_perturbation import add_arm_with_perturbed_masses
from nsimp_drake.tasks.pose_trajectory_source import PoseTrajectorySource
from nsimp_drake.tasks.reachability import check_poses_reachable, check_sampled_path
from nsimp_drake.tasks.trajectories import make_trajectory
from nsimp_drake.validation import FieldError

# Outputs logged when the controller has them; errors and ν are recomputed from the true state.
LOGGED_CONTROLLER_OUTPUTS = ("tau", "gamma", "limit_activity")


@dataclass
class DiagramHandles:
    """Named pieces of a built diagram, for setting up contexts and reading logs."""

    plant: MultibodyPlant
    frame_E: Frame
    plant_dynamics: ArmDynamics  # a standalone copy of the simulated plant's model
    controller: System  # NullSpaceImpedanceController or a baseline, with the same port names
    trajectory_source: System  # a PoseTrajectorySource, or the caller's own source
    disturbance: ExternalForceDisturbance
    loggers: dict[str, VectorLogSink]
    effects: EffectHandles
    q0: np.ndarray
    scenario: Scenario  # the scenario as built: resolved, every per-arm default filled in
    monitor: SafetyMonitor | None = None  # None when the scenario turns it off


def add_simulated_arm(plant: MultibodyPlant, scenario: Scenario) -> Frame:
    """Adds the scenario's arm (masses perturbed if the scenario says so), frame E and the payload."""
    arm = scenario.load_arm()
    add_arm_with_perturbed_masses(plant, scenario.plant_effects.mass_perturbation, arm=arm)
    frame_E = add_end_effector_frame(plant, scenario.p_FE_F, arm=arm)
    add_flange_payload(plant, scenario.plant.payload, arm=arm)
    return frame_E


def make_plant_dynamics(scenario: Scenario) -> ArmDynamics:
    """ArmDynamics of a standalone copy of the simulated plant (truth, not the controller's model)."""
    plant = MultibodyPlant(0.0)
    frame_E = add_simulated_arm(plant, scenario)
    plant.Finalize()
    return ArmDynamics(plant, frame_E)


def make_controller(scenario: Scenario, q0: np.ndarray, trajectory=None) -> System:
    """The scenario's controller, with its own model plant (null-space basis anchored at q0).

    The joint-space baselines track a differential-IK joint reference of `trajectory`.
    """
    scenario = scenario.resolved()
    config = scenario.controller
    arm = scenario.load_arm()
    model_plant, model_frame_E = make_arm_model_plant(scenario.p_FE_F, config.model_payload,
                                                      arm=arm)
    dynamics = ArmDynamics(model_plant, model_frame_E)
    if isinstance(config, NullSpaceImpedanceConfig):
        m = config.task_dimension
        basis = NullSpaceBasis.anchored_at(dynamics.jacobian(q0)[:m])
        limits = config.limits.resolve(arm.limits, config.period_s)
        law = NullSpaceImpedanceLaw(dynamics, config.gains, m, config.estimator, basis,
                                    singularity=config.singularity, limits=limits)
        return NullSpaceImpedanceController(law, config.period_s)
    if isinstance(config, CartesianImpedanceConfig):
        return CartesianImpedanceController.from_config(config, dynamics)
    reference = joint_reference(scenario, dynamics, q0, trajectory)
    if isinstance(config, JointPidConfig):
        return make_joint_pid_controller(config, reference, dynamics.n)
    if isinstance(config, JointInverseDynamicsConfig):
        return make_joint_inverse_dynamics_controller(config, model_plant, reference)
    raise TypeError(f"unknown controller config {type(config).__name__}")


def check_path(scenario: Scenario, plant_dynamics: ArmDynamics, trajectory, q0: np.ndarray,
               waypoint_solutions: list[np.ndarray]) -> None:
    """Refuses (FieldError) a path that comes within `scenario.checks.singularity_margin` of a
    singular configuration or exceeds the joint velocity limits (`check_sampled_path`).

    A moving path is sampled by differential IK from q0 at `checks.sample_period_s` (the
    baselines' joint reference, its posture pull toward q_d included) until it ends or the
    run does; a held pose is its IK solution (`waypoint_solutions`).
    """
    checks = scenario.checks
    checks.validate()
    m = task_dimension(scenario.controller)
    arm = scenario.load_arm()
    if not hasattr(trajectory, "end_time"):
        q = np.array(waypoint_solutions)
        poses = trajectory.waypoint_poses()
        check_sampled_path(plant_dynamics, poses.__getitem__, np.zeros(len(q)), q,
                           np.zeros_like(q), m, checks, arm.limits, arm.joint_names())
        return
    end_time = min(scenario.duration_s, trajectory.end_time())
    try:
        path = joint_reference(scenario, plant_dynamics, q0, trajectory,
                               JointReferenceConfig(step_s=checks.sample_period_s),
                               end_time=max(end_time, checks.sample_period_s), task_dimension=m)
    except ValueError as error:
        if "leaves the limits" not in str(error):
            raise
        raise FieldError("trajectory", "a path the arm can follow within its joint position "
                         f"limits (differential IK every {checks.sample_period_s} s)", str(error)
                         ) from error
    check_sampled_path(plant_dynamics, lambda k: trajectory.sample(path.times[k]).X_WE(),
                       path.times, path.q_knots, path.v_knots, m, checks, arm.limits,
                       arm.joint_names())

MIN_TASK_SINGULAR_VALUE = 1e-6
"""Smallest singular value of the task Jacobian J(q0) a run may start from; below it, J has
lost rank (an arm at q = 0 or with its elbow straight gives about 1e-17)."""


def check_task_jacobian_rank(J: np.ndarray, q0: np.ndarray) -> float:
    """σ_min of the task Jacobian J (m, n) at q0; FieldError naming q0 if J has lost rank."""
    sigma_min = float(np.linalg.svd(J, compute_uv=False)[-1])
    if not sigma_min >= MIN_TASK_SINGULAR_VALUE:
        raise FieldError("q0", "a configuration where the task Jacobian J has full rank "
                         f"(σ_min(J) ≥ {MIN_TASK_SINGULAR_VALUE:g})", q0,
                         f"σ_min(J) = {sigma_min:.3g}: a singular configuration")
    return sigma_min


def check_scenario(scenario: Scenario, check_trajectory: bool = True
                   ) -> tuple[Scenario, ArmDynamics]:
    """Every check of `scenario` that needs no controller built, before Drake sees a value it
    would assert on (a time step < 0, a 2-entry p_FE_F); returns the resolved scenario
    (`Scenario.resolved`) and the simulated plant's model.

    Raises FieldError for a value out of range or beyond the arm's joint limits, a singular
    q0, a disturbance the arm cannot take (`check_disturbances`) and, with
    `check_trajectory`, a trajectory pose out of reach or a path that comes within the
    singularity margin or beyond the velocity limits (`check_path`).
    """
    scenario.validate()
    scenario = scenario.resolved()
    plant_dynamics = make_plant_dynamics(scenario)
    q0 = np.asarray(scenario.q0, float)
    m = task_dimension(scenario.controller)
    J = plant_dynamics.jacobian(q0)[:m]
    check_task_jacobian_rank(J, q0)
    check_disturbances(plant_dynamics, scenario.disturbances, J.shape[1] - m)
    if check_trajectory:
        trajectory = make_trajectory(scenario.trajectory, plant_dynamics.pose(q0))
        solutions = check_poses_reachable(plant_dynamics.plant, plant_dynamics.frame_E,
                                          trajectory.waypoint_poses(), q0, position_only=m < 6)
        check_path(scenario, plant_dynamics, trajectory, q0, solutions)
    return scenario, plant_dynamics


def make_diagram(scenario: Scenario, meshcat: Meshcat | None = None, *,
                 extra_spatial_forces: Callable[[DiagramBuilder, MultibodyPlant], list[OutputPort]]
                 | None = None,
                 trajectory_source: Callable[[RigidTransform], System] | None = None,
                 ) -> tuple[Diagram, DiagramHandles]:
    """The closed loop: plant + SceneGraph, trajectory, posture, disturbance, controller, loggers.

    `extra_spatial_forces`, if given, adds systems to the builder and returns more
    `applied_spatial_force` ports (e.g. a push triggered from a Meshcat button); they are
    applied to the plant beside the scenario's disturbances.
    `trajectory_source`, if given, makes the desired-pose source from E's start pose
    X_WE(q0) in place of the scenario's trajectory (e.g. a target moved live). It must
    have the ports of PoseTrajectorySource and a `trajectory()` whose `sample(t)` and
    `waypoint_poses()` describe what it outputs.
    Raises FieldError for an invalid scenario, before Drake sees its values: a value out
    of range, a singular q0, a force on a body that cannot take one, an unreachable pose.
    """
    scenario, plant_dynamics = check_scenario(scenario,
                                              check_trajectory=trajectory_source is None)
    builder = DiagramBuilder()
    # Unsampled output ports: a discrete update at t_k (the controller's estimator) must
    # read the plant's state x_k, as the torque it outputs does, not x_(k+1).
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=scenario.plant.time_step_s, use_sampled_output_ports=False),
        builder,
    )
    plant.set_name("plant")
    frame_E = add_simulated_arm(plant, scenario)
    plant.Finalize()

    q0 = np.asarray(scenario.q0, float)
    m = task_dimension(scenario.controller)
    X_WE0 = plant_dynamics.pose(q0)
    source = (PoseTrajectorySource(make_trajectory(scenario.trajectory, X_WE0))
              if trajectory_source is None else trajectory_source(X_WE0))
    trajectory = source.trajectory()
    if trajectory_source is not None:
        check_poses_reachable(plant_dynamics.plant, plant_dynamics.frame_E,
                              trajectory.waypoint_poses(), q0, position_only=m < 6)
    source = builder.AddNamedSystem("trajectory", source)
    posture = builder.AddNamedSystem("posture", ConstantVectorSource(scenario.preferred_posture()))
    controller = builder.AddNamedSystem("controller", make_controller(scenario, q0, trajectory))
    disturbance_basis = NullSpaceBasis.anchored_at(plant_dynamics.jacobian(q0)[:m])
    disturbance = builder.AddNamedSystem(
        "disturbance",
        ExternalForceDisturbance(plant_dynamics, scenario.disturbances, disturbance_basis),
    )

    state = plant.get_state_output_port()
    effects = apply_plant_effects(builder, plant, scenario.plant_effects,
                                  controller.GetInputPort("estimated_state"), state,
                                  controller.GetOutputPort("tau"), scenario.controller.period_s)
    builder.Connect(state, disturbance.GetInputPort("state"))
    sources = {"X_WE_desired": source.GetOutputPort("X_WE_desired"),
               "V_WE_desired": source.GetOutputPort("V_WE_desired"),
               "A_WE_desired": source.GetOutputPort("A_WE_desired"),
               "q_desired": posture.get_output_port()}
    # Only where the law reads it: its periodic update costs every tick of every run.
    if (isinstance(scenario.controller, NullSpaceImpedanceConfig)
            and scenario.controller.estimator in ESTIMATORS_NEEDING_TAU_EXT):
        model_plant, model_frame_E = make_arm_model_plant(scenario.p_FE_F,
                                                          scenario.controller.model_payload,
                                                          arm=scenario.load_arm())
        sensor = builder.AddNamedSystem("tau_ext_sensor", ExternalTorqueSensor(
            ArmDynamics(model_plant, model_frame_E), scenario.controller.period_s))
        builder.Connect(state, sensor.GetInputPort("state"))
        builder.Connect(effects.applied_tau, sensor.GetInputPort("tau_applied"))
        sources["tau_external_measured"] = sensor.GetOutputPort("tau_ext")
    for name, port in sources.items():
        if controller.HasInputPort(name):
            builder.Connect(port, controller.GetInputPort(name))
    spatial_forces = [disturbance.GetOutputPort("applied_spatial_force")]
    if extra_spatial_forces is not None:
        spatial_forces += extra_spatial_forces(builder, plant)
    if len(spatial_forces) == 1:
        builder.Connect(spatial_forces[0], plant.get_applied_spatial_force_input_port())
    else:
        mux = builder.AddNamedSystem("spatial_forces",
                                     ExternallyAppliedSpatialForceMultiplexer(len(spatial_forces)))
        for i, port in enumerate(spatial_forces):
            builder.Connect(port, mux.get_input_port(i))
        builder.Connect(mux.get_output_port(), plant.get_applied_spatial_force_input_port())
    builder.Connect(disturbance.GetOutputPort("applied_generalized_force"),
                    effects.generalized_force_input)

    period = scenario.controller.period_s
    loggers = {"state": LogVectorOutput(state, builder, period),
               "tau_ext": LogVectorOutput(disturbance.GetOutputPort("tau_ext"), builder, period),
               "tau_applied": LogVectorOutput(effects.applied_tau, builder, period)}
    for name in LOGGED_CONTROLLER_OUTPUTS:
        if controller.HasOutputPort(name):
            loggers[name] = LogVectorOutput(controller.GetOutputPort(name), builder, period)
    for name, logger in loggers.items():
        logger.set_name(f"log_{name}")

    monitor = None
    if scenario.monitor.enabled:
        monitor = builder.AddNamedSystem("safety_monitor",
                                         make_safety_monitor(scenario, plant_dynamics))
        builder.Connect(state, monitor.GetInputPort("state"))
        builder.Connect(controller.GetOutputPort("tau"), monitor.GetInputPort("tau"))
        builder.Connect(source.GetOutputPort("X_WE_desired"), monitor.GetInputPort("X_WE_desired"))
        builder.Connect(disturbance.GetOutputPort("tau_ext"), monitor.GetInputPort("tau_external"))

    if meshcat is not None:
        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat,
                                       MeshcatVisualizerParams(role=Role.kIllustration))
    diagram = builder.Build()
    diagram.set_name(scenario.name)
    return diagram, DiagramHandles(plant, frame_E, plant_dynamics, controller, source, disturbance,
                                   loggers, effects, q0, scenario, monitor)


def make_safety_monitor(scenario: Scenario, plant_dynamics: ArmDynamics) -> SafetyMonitor:
    """The scenario's safety monitor, on the arm's limits (`Arm.limits`: its model's, even when
    the plant's torque limits are off) and the scenario's bounds."""
    arm = scenario.load_arm()
    return SafetyMonitor(plant_dynamics, scenario.monitor.bounds(arm.limits),
                         scenario.controller.period_s, arm.joint_names())
