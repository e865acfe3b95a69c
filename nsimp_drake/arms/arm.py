"""One arm: its model file and the data that go with it (`ArmData`), and how it is added to a
plant (`Arm`). The arm's limits, read once from its model with any overrides applied, are
`Arm.limits`: the one place to read them.

An arm is any fixed-base chain (or tree) of one-degree-of-freedom joints in a URDF or SDF
file. Its base frame is welded to the world. Every moving joint is actuated: a joint the
file gives no actuator (a URDF joint with no `<transmission>`) gets one with unit gear
ratio and no rotor inertia, its effort limit from the joint's own `<limit effort>` (else
unlimited), and a warning says so.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex

from nsimp_drake.arms.parsing import (
    file_joint_efforts,
    make_parser,
    model_format,
    resolve_model,
    scaled_inertia_text,
)
from nsimp_drake.validation import check_number, check_vector, field_path

__all__ = ["Arm", "ArmData", "JointLimits", "check_posture"]

_WARNED: set[str] = set()  # model files already warned about (once per process)


@dataclass(frozen=True)
class ArmData:
    """What the project knows about one arm beyond its model file. Tuples are per joint.

    Empty tuples mean "none" (no estimate, no override); see each field.
    """

    name: str  # label, e.g. "iiwa14"
    model: str  # the URDF/SDF: a package:// URL or a file path
    base_frame: str  # welded to the world
    flange_frame: str  # the tool flange F; frame E is offset from it
    elbow_body: str  # the body pushes, collisions, plots and replays call the elbow
    # Where pushes and collisions act on the elbow body, in its frame [m].
    elbow_push_point: tuple[float, float, float] = (0.0, 0.0, 0.0)
    # Bodies whose origins, with the elbow's, span the plane the elbow swings out of in
    # the null space; "" means the base frame's and the flange frame's bodies.
    shoulder_body: str = ""
    wrist_body: str = ""
    default_q0: tuple[float, ...] = ()  # default posture [rad]; () is mid-range
    friction_viscous: tuple[float, ...] = ()  # f_v [N m s/rad]; () is no estimate
    friction_coulomb: tuple[float, ...] = ()  # f_c [N m]
    pid_kp: tuple[float, ...] = ()  # joint PID gains of the tuning tool [N m/rad]; () is none
    pid_ki: tuple[float, ...] = ()  # [N m/(rad s)]
    pid_kd: tuple[float, ...] = ()  # [N m s/rad]
    velocity_limits: tuple[float, ...] = ()  # override of the file's |q̇| limits [rad/s]
    effort_limits: tuple[float, ...] = ()  # override of the file's |τ| limits [N m]
    package_xml: str = ""  # a user's package.xml, for package:// URLs of their own


@dataclass(frozen=True)
class JointLimits:
    """The arm's joint limits, per joint in velocity order (velocity and effort symmetric)."""

    position_lower: np.ndarray  # [rad]
    position_upper: np.ndarray  # [rad]
    velocity: np.ndarray  # |q̇| ≤ velocity [rad/s]
    effort: np.ndarray  # |τ| ≤ effort [N m]


class Arm:
    """An arm ready to be added to plants. Build it from `ArmData` (`arms.config.load_arm`
    checks the data and reports bad fields; here a bad file raises ValueError)."""

    def __init__(self, data: ArmData):
        self.data = data
        self.path = resolve_model(data.model, data.package_xml)
        self.format = model_format(self.path)

    @property
    def name(self) -> str:
        """The arm's label."""
        return self.data.name

    @property
    def flange_frame(self) -> str:
        """Name of the flange frame F."""
        return self.data.flange_frame

    @property
    def elbow_body(self) -> str:
        """Name of the elbow body."""
        return self.data.elbow_body

    def swivel_bodies(self) -> tuple[str, str, str]:
        """(shoulder, elbow, wrist) body names for the elbow's swivel plane."""
        probe = self._probe
        shoulder = self.data.shoulder_body or probe.GetFrameByName(self.data.base_frame).body().name()
        wrist = self.data.wrist_body or probe.GetFrameByName(self.data.flange_frame).body().name()
        return shoulder, self.data.elbow_body, wrist

    def add_to(self, plant: MultibodyPlant, X_WBase: RigidTransform | None = None,
               link_mass_factor: Callable[[str], float] | None = None
               ) -> tuple[ModelInstanceIndex, dict[str, float]]:
        """Adds the arm to an unfinalized `plant`, its base welded to the world at `X_WBase`.

        With `link_mass_factor`, each moving link's mass and inertia are scaled by
        `link_mass_factor(link name)` (the file is re-read with them changed, and parsed from
        that text: mesh files must then be named by package:// URLs, not relative paths).
        Returns the model instance and {link name: factor} (empty without `link_mass_factor`).
        """
        parser = make_parser(plant, self.data.package_xml)
        factors: dict[str, float] = {}
        if link_mass_factor is None:
            if "://" in self.data.model:
                (instance,) = parser.AddModels(url=self.data.model)
            else:
                (instance,) = parser.AddModels(file_name=str(self.path))
        else:
            text, factors = scaled_inertia_text(self.path, link_mass_factor)
            (instance,) = parser.AddModelsFromString(text, self.format)
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(self.data.base_frame, instance),
                         X_WBase if X_WBase is not None else RigidTransform())
        self._complete(plant, instance)
        return instance, factors

    def _complete(self, plant: MultibodyPlant, instance: ModelInstanceIndex) -> None:
        """Adds the missing actuators and applies the limit overrides."""
        joints = {plant.get_joint(index).name(): plant.get_joint(index)
                  for index in plant.GetJointIndices(instance)
                  if plant.get_joint(index).num_velocities() == 1}
        # (GetJointActuatorIndices(instance) lists nothing before Finalize.)
        actuators = {actuator.joint().name(): actuator
                     for actuator in map(plant.get_joint_actuator, plant.GetJointActuatorIndices())
                     if actuator.model_instance() == instance}
        missing = [name for name in joints if name not in actuators]
        if missing:
            efforts = file_joint_efforts(self.path)
            for name in missing:
                actuators[name] = plant.AddJointActuator(f"{name}_actuator", joints[name],
                                                         efforts.get(name, np.inf))
            if str(self.path) not in _WARNED:
                _WARNED.add(str(self.path))
                warnings.warn(
                    f"{self.path}: joints {', '.join(missing)} have no transmission; each gets "
                    "an actuator with unit gear ratio and no rotor inertia (effort limit from "
                    "the joint's <limit effort>, else none)", stacklevel=3)
        if self.data.velocity_limits or self.data.effort_limits:
            order = self.joint_names()
            for name, limit in zip(order, self.data.velocity_limits):
                joints[name].set_velocity_limits([-limit], [limit])
            for name, limit in zip(order, self.data.effort_limits):
                actuators[name].set_effort_limit(limit)

    @cached_property
    def _file_plant(self) -> MultibodyPlant:
        """A finalized plant of the file as it is (bar missing actuators): no overrides."""
        plant = MultibodyPlant(0.0)
        bare = Arm(dataclasses.replace(self.data, velocity_limits=(), effort_limits=()))
        bare.add_to(plant)
        plant.Finalize()
        return plant

    def joint_names(self) -> list[str]:
        """The moving joints' names, in velocity (= q) order."""
        plant = self._file_plant
        joints = [plant.get_joint(index) for index in plant.GetJointIndices()
                  if plant.get_joint(index).num_velocities() == 1]
        return [joint.name() for joint in sorted(joints, key=lambda joint: joint.velocity_start())]

    def parse(self) -> MultibodyPlant:
        """A finalized plant holding only this arm (parsed once; Drake's parser raises
        RuntimeError for a file it cannot read)."""
        return self._probe

    @cached_property
    def _probe(self) -> MultibodyPlant:
        """A finalized plant holding only this arm, to read its structure and limits."""
        if not (self.data.velocity_limits or self.data.effort_limits):
            return self._file_plant
        plant = MultibodyPlant(0.0)
        self.add_to(plant)
        plant.Finalize()
        return plant

    def check_structure(self) -> None:
        """Raises ValueError unless the arm is a fixed-base arm of 1-DOF joints, actuated in
        velocity order (the controllers' torque goes to the plant's actuation input as is)."""
        plant = self._probe
        n = plant.num_velocities()
        if plant.num_positions() != n or any(plant.get_joint(i).num_velocities() > 1
                                             for i in plant.GetJointIndices()):
            raise ValueError("a fixed-base arm of one-degree-of-freedom joints (is every link "
                             "connected to the base?)")
        if n == 0:
            raise ValueError("an arm with at least one moving joint")
        order = [plant.get_joint_actuator(index).joint().velocity_start()
                 for index in plant.GetJointActuatorIndices()]
        if order != list(range(n)):
            raise ValueError("an arm whose actuators (transmissions) are listed in joint order")

    @property
    def num_joints(self) -> int:
        """n, the number of joints (positions = velocities = actuators)."""
        return self._probe.num_velocities()

    @cached_property
    def limits(self) -> JointLimits:
        """The joint limits: the file's, with this arm's overrides applied."""
        plant = self._probe
        effort = np.array([plant.get_joint_actuator(index).effort_limit()
                           for index in plant.GetJointActuatorIndices()])
        return JointLimits(plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits(),
                           plant.GetVelocityUpperLimits(), effort)

    def default_posture(self) -> np.ndarray:
        """q0 [rad]: the arm's default posture, else the middle of each joint's range (0 if
        the joint is unlimited)."""
        if self.data.default_q0:
            return np.asarray(self.data.default_q0, float)
        lower, upper = self.limits.position_lower, self.limits.position_upper
        middle = 0.5 * (lower + upper)
        return np.where(np.isfinite(middle), middle, 0.0)


def check_posture(path: str, q, limits: JointLimits) -> np.ndarray:
    """`q` [rad] as an array if it has one entry per joint, each within its limits; else FieldError."""
    values = check_vector(path, q, limits.position_lower.size, unit="rad")
    for i, value in enumerate(list(q)):
        check_number(field_path(path, i), value, float(limits.position_lower[i]),
                     float(limits.position_upper[i]), unit="rad")
    return values
