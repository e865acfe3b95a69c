"""The typed scenario schema, loaded from YAML with Drake's `yaml_load_typed`.

Layering: the dataclass defaults, then the file, then command-line overrides.
Unknown keys are an error. Variants are chosen with YAML tags, for example
`arm: !ArmModelFile {...}`, `trajectory: !HoldPoseConfig {}` or
`disturbances: [!ForcePulse {start_s: 3.0}]`. A refused value names the file (or `--set`),
the line and column, and its YAML path.

Defaults that belong to the arm are left empty in the schema and mean "the arm's own":
the start posture `q0`, a `ForcePulse`'s body and point (the elbow), the friction
estimates, the joint PID's tuned gains and the Cartesian impedance's damping.
`Scenario.resolved()` fills them in from the chosen arm, in this one place; the
diagram builder and every other consumer work on the resolved copy.
"""

# No `from __future__ import annotations`: yaml_load_typed reads real annotation types.
import copy
from dataclasses import dataclass, field
from pathlib import Path
from typing import Union

import numpy as np
from pydrake.systems.analysis import SimulatorConfig

from nsimp_drake.arms.arm import Arm, check_posture
from nsimp_drake.arms.config import (
    ArmConfig,
    ArmPreset,
    load_arm,
    with_model_relative_to,
)
from nsimp_drake.arms.model_file import critical_cartesian_damping
from nsimp_drake.arms.payload import PayloadConfig
from nsimp_drake.controllers.configs import (
    CartesianImpedanceConfig,
    ControllerConfig,
    JointPidConfig,
    NullSpaceImpedanceConfig,
    task_dimension,
)
from nsimp_drake.experiments.yaml_input import YamlLocations, load_typed, read_text_file
from nsimp_drake.plant.disturbances import ForcePulse, JointTorque, NullSpaceTorque
from nsimp_drake.plant.effects_config import PlantEffectsConfig
from nsimp_drake.tasks.hold_pose import HoldPoseConfig
from nsimp_drake.tasks.trajectories import WaypointTrajectoryConfig
from nsimp_drake.validation import FieldError, check_number, check_vector, field_path

__all__ = ["PlantConfig", "Scenario", "load_scenario", "load_scenario_located", "shorten",
           "task_dimension"]


@dataclass
class PlantConfig:
    """The simulated arm."""

    # Time step of the discrete MultibodyPlant [s]; equal to the controller period.
    time_step_s: float = 1e-3
    # A payload on the flange, part of the simulated plant only.
    payload: PayloadConfig = field(default_factory=PayloadConfig)


@dataclass
class Scenario:
    """One closed-loop experiment: plant, controller, task, disturbances and run length."""

    # Name used in plots and file names.
    name: str = "unnamed"
    # Simulated time [s].
    duration_s: float = 12.0
    # Metrics ignore the first this-many seconds [s].
    metrics_start_s: float = 1.0
    # The arm, simulated and modelled: one of the project's arms, !ArmPreset {name: ...}
    # (arms.config.PRESETS; the first is the default), or any arm from its model file,
    # !ArmModelFile {model, base_frame, flange_frame, elbow_body, ...}.
    arm: ArmConfig = field(default_factory=ArmPreset)
    # Initial joint positions [rad], one per joint; empty means the arm's default posture.
    # The robot starts at rest.
    q0: list[float] = field(default_factory=list)
    # Preferred posture q_d of the null-space impedance [rad]; empty means q0.
    q_desired: list[float] = field(default_factory=list)
    # Tool point E in the flange frame F [m].
    p_FE_F: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.1])
    # The simulated plant.
    plant: PlantConfig = field(default_factory=PlantConfig)
    # Realistic effects on the simulated plant (all off by default): mass errors, friction,
    # torque limits, a torque delay, measurement noise.
    plant_effects: PlantEffectsConfig = field(default_factory=PlantEffectsConfig)
    # The controller: the null-space impedance controller (the default) or a baseline.
    controller: ControllerConfig = field(default_factory=NullSpaceImpedanceConfig)
    # The desired end-effector motion, starting from E's pose at q0.
    trajectory: Union[WaypointTrajectoryConfig, HoldPoseConfig] = field(
        default_factory=WaypointTrajectoryConfig
    )
    # Disturbances acting on the simulated arm.
    disturbances: list[Union[ForcePulse, NullSpaceTorque, JointTorque]] = field(default_factory=list)
    # Drake's simulator settings (the plant is discrete, so integration settings barely matter).
    simulator: SimulatorConfig = field(default_factory=SimulatorConfig)

    def load_arm(self) -> Arm:
        """The scenario's arm (FieldError naming the `arm` field if it is wrong)."""
        return load_arm(self.arm)

    def initial_posture(self) -> np.ndarray:
        """q0 [rad]: `q0`, or the arm's default posture when it is empty."""
        return np.asarray(self.q0, float) if self.q0 else self.load_arm().default_posture()

    def preferred_posture(self) -> np.ndarray:
        """q_d [rad]: `q_desired`, or the initial posture when it is empty."""
        return np.asarray(self.q_desired, float) if self.q_desired else self.initial_posture()

    def resolved(self) -> "Scenario":
        """A copy with every per-arm default filled in from the arm (module docstring).

        Idempotent. Raises FieldError when a field needs the arm's data and the arm has
        none (friction on without estimates, a joint PID without tuned gains).
        """
        arm = self.load_arm()
        data = arm.data
        scenario = copy.deepcopy(self)
        if not scenario.q0:
            scenario.q0 = arm.default_posture().tolist()
        for disturbance in scenario.disturbances:
            if isinstance(disturbance, ForcePulse) and not disturbance.p_BoBq_B:
                elbow = disturbance.body in ("", data.elbow_body)
                disturbance.p_BoBq_B = list(data.elbow_push_point if elbow else (0.0, 0.0, 0.0))
            if isinstance(disturbance, ForcePulse) and not disturbance.body:
                disturbance.body = data.elbow_body
        friction = scenario.plant_effects.friction
        for name, values in (("viscous", data.friction_viscous), ("coulomb", data.friction_coulomb)):
            if not getattr(friction, name):
                if friction.enabled and not values:
                    raise FieldError(f"plant_effects.friction.{name}", "a list of one value >= 0 "
                                     f"per joint (the arm {data.name!r} has no estimates)", [])
                setattr(friction, name, list(values))
        controller = scenario.controller
        if isinstance(controller, JointPidConfig):
            for name, values in (("kp", data.pid_kp), ("ki", data.pid_ki), ("kd", data.pid_kd)):
                if not getattr(controller, name):
                    if not values:
                        raise FieldError(f"controller.{name}", "given (the arm "
                                         f"{data.name!r} has no tuned PID gains: run python -m "
                                         "nsimp_drake.experiments.pid_tuning)", [])
                    setattr(controller, name, list(values))
        if isinstance(controller, CartesianImpedanceConfig) and not controller.D:
            check_vector("controller.K", controller.K, 6, 0.0, low_open=True)
            controller.D = critical_cartesian_damping(arm, controller.K, scenario.p_FE_F)
        return scenario

    def validate(self) -> None:
        """Raises FieldError naming the field and the allowed range for any bad value.

        Checks the resolved scenario (`resolved()`), against the arm's joint count and limits.
        """
        arm = self.load_arm()
        scenario = self.resolved()
        n = arm.num_joints
        duration = check_number("duration_s", scenario.duration_s, 0.0, low_open=True, unit="s")
        check_number("metrics_start_s", scenario.metrics_start_s, 0.0, duration, high_open=True,
                     unit="s")
        check_posture("q0", scenario.q0, arm.limits)
        if scenario.q_desired:
            check_posture("q_desired", scenario.q_desired, arm.limits)
        check_vector("p_FE_F", scenario.p_FE_F, 3, unit="m")
        time_step = check_number("plant.time_step_s", scenario.plant.time_step_s, 0.0, low_open=True,
                                 unit="s")
        scenario.plant.payload.validate("plant.payload")
        scenario.plant_effects.validate(n)
        controller = scenario.controller
        controller.validate(n)
        if not np.isclose(controller.period_s, time_step, rtol=1e-9, atol=0.0):
            raise FieldError("controller.period_s", f"equal to plant.time_step_s = {time_step} s "
                             "(the torque is computed from the sampled state with no hold)",
                             controller.period_s)
        scenario.trajectory.validate()
        names = [d.name for d in scenario.disturbances]
        if len(set(names)) != len(names):
            raise FieldError("disturbances", "a list with distinct names", names)
        for i, disturbance in enumerate(scenario.disturbances):
            path = field_path("disturbances", i)
            disturbance.validate(path)
            # One that starts at or after the end would never act, and be lost silently.
            check_number(field_path(path, "start_s"), disturbance.start_s, 0.0, duration,
                         high_open=True, unit=f"s, within the run: duration_s = {duration:g} s")
        check_number("simulator.target_realtime_rate", scenario.simulator.target_realtime_rate, 0.0)


def load_scenario_located(path: str | Path, overrides: str | None = None,
                          argument: str = "scenario") -> tuple[Scenario, YamlLocations]:
    """Reads and validates a scenario file with YAML `overrides` on top (e.g. "duration_s: 2").

    Returns the scenario and where each of its fields was written, so that a refusal
    found later (building the diagram) can be blamed on the file or on `--set`:
    `with locations.blaming(): make_diagram(scenario)`. Raises InputError or FieldError
    (one line: file or `--set`, line and column, YAML path, allowed range, value);
    `argument` names the file in a refusal to read it. A model file's relative path
    (`arm: !ArmModelFile {model: ...}`) is relative to the scenario file's folder.
    """
    path = Path(path)
    locations = YamlLocations(str(path))
    scenario = load_typed(Scenario, read_text_file(path, argument), str(path),
                          locations=locations)
    if overrides:
        scenario = load_typed(Scenario, overrides, "--set", defaults=scenario,
                              locations=locations)
    scenario.arm = with_model_relative_to(scenario.arm, path.parent)
    with locations.blaming():
        scenario.validate()
    return scenario, locations


def load_scenario(path: str | Path, overrides: str | None = None) -> Scenario:
    """Reads and validates a scenario file, then YAML `overrides` on top (e.g. "duration_s: 2").

    Raises FieldError for unknown keys, wrong types and values out of range, naming the
    file (or `--set`), the line and the field; see `load_scenario_located`.
    """
    return load_scenario_located(path, overrides)[0]


def shorten(scenario: Scenario, duration_s: float, source: str = "--duration") -> list[str]:
    """Cuts `scenario` to `duration_s` [s] for a quick look; returns what that changed, in words.

    The metrics window starts at most halfway, and the disturbances that would start at
    or after the new end are left out (each one said), so that nothing is lost silently.
    """
    check_number(source, duration_s, 0.0, low_open=True, unit="s")
    changes = []
    if duration_s == scenario.duration_s:
        return changes
    scenario.duration_s = float(duration_s)
    if scenario.metrics_start_s > 0.5 * duration_s:
        changes.append(f"metrics_start_s {scenario.metrics_start_s:g} s -> {0.5 * duration_s:g} s")
        scenario.metrics_start_s = 0.5 * duration_s
    kept = [d for d in scenario.disturbances if d.start_s < duration_s]
    changes += [f"disturbance {d.name!r} (starts at {d.start_s:g} s) left out"
                for d in scenario.disturbances if d.start_s >= duration_s]
    scenario.disturbances = kept
    return changes
