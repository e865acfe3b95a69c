"""Choosing the arm in a scenario: `arm: !ArmPreset {name: iiwa14}` (the default),
`!ArmPreset {name: panda}`, or `!ArmModelFile {model, base_frame, flange_frame, elbow_body,
...}` for any fixed-base arm of one-degree-of-freedom joints in a URDF or SDF file.

`load_arm(config)` checks the config and returns the `Arm` (cached: the same config gives
the same object). A model file's relative path is relative to the file that names it
(`with_model_relative_to`, which the scenario and comparison loaders apply).
"""

# No `from __future__ import annotations`: yaml_load_typed reads real annotation types.
import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Union

from pydrake.common.yaml import yaml_dump_typed

from nsimp_drake.arms import iiwa14, panda
from nsimp_drake.arms.arm import Arm, ArmData, check_posture
from nsimp_drake.validation import FieldError, check_choice, check_vector, field_path

__all__ = ["PRESETS", "ArmConfig", "ArmModelFile", "ArmPreset", "default_arm", "load_arm",
           "with_model_relative_to"]

PRESETS: dict[str, ArmData] = {"iiwa14": iiwa14.ARM, "panda": panda.ARM}
"""The project's own arms, by `ArmPreset.name`; the first is the default."""


@dataclass
class ArmPreset:
    """One of the project's arms, with all its data (limits, posture, friction, PID gains)."""

    # iiwa14 (KUKA LBR iiwa 14 R820) or panda (Franka Emika Panda).
    name: str = next(iter(PRESETS))


@dataclass
class ArmModelFile:
    """Any fixed-base arm of one-degree-of-freedom joints, from its URDF or SDF file."""

    # The model: a file path (relative to the scenario file) or a package:// URL.
    model: str = ""
    # Frame welded to the world.
    base_frame: str = ""
    # The tool flange F (frame E is p_FE_F from it).
    flange_frame: str = ""
    # The body that pushes, collisions, plots and the replay call the elbow.
    elbow_body: str = ""
    # Where pushes and collisions act on the elbow body, in its frame [m].
    elbow_push_point: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    # Default posture [rad], n entries; empty means the middle of each joint's range.
    q0: list[float] = field(default_factory=list)
    # Joint speed limits [rad/s], n entries > 0; empty means the file's.
    velocity_limits: list[float] = field(default_factory=list)
    # Joint torque limits [N m], n entries > 0; empty means the file's (joints without
    # a transmission: their <limit effort>, else none).
    effort_limits: list[float] = field(default_factory=list)
    # Joint friction estimates f_v [N m s/rad] and f_c [N m], n entries >= 0 each; empty means
    # none (then plant_effects.friction must give them).
    friction_viscous: list[float] = field(default_factory=list)
    friction_coulomb: list[float] = field(default_factory=list)
    # A package.xml for package:// URLs of your own package; empty means none.
    package_xml: str = ""


ArmConfig = Union[ArmPreset, ArmModelFile]
"""The arm of a scenario, chosen by YAML tag."""

_CACHE: dict[str, Arm] = {}


def default_arm() -> Arm:
    """The default arm, `!ArmPreset {}`."""
    return load_arm(ArmPreset())


def with_model_relative_to(config: ArmConfig, folder: Path) -> ArmConfig:
    """`config` with a relative model (and package.xml) path made absolute against `folder`."""
    if not isinstance(config, ArmModelFile):
        return config
    changes = {}
    for name in ("model", "package_xml"):
        value = getattr(config, name)
        if value and "://" not in value and not Path(value).is_absolute():
            changes[name] = str((Path(folder) / value).resolve())
    return dataclasses.replace(config, **changes)


def load_arm(config: ArmConfig, path: str = "arm") -> Arm:
    """The `Arm` of `config`; FieldError naming the field (under `path`) if it is wrong."""
    key = yaml_dump_typed(config)
    if key not in _CACHE:
        if isinstance(config, ArmPreset):
            check_choice(field_path(path, "name"), config.name, tuple(PRESETS))
            _CACHE[key] = Arm(PRESETS[config.name])
        elif isinstance(config, ArmModelFile):
            _CACHE[key] = _load_model_file(config, path)
        else:
            raise FieldError(path, "!ArmPreset or !ArmModelFile", type(config).__name__)
    return _CACHE[key]


def _load_model_file(config: ArmModelFile, path: str) -> Arm:
    data = ArmData(name=Path(config.model).stem, model=config.model, base_frame=config.base_frame,
                   flange_frame=config.flange_frame, elbow_body=config.elbow_body,
                   package_xml=config.package_xml)
    try:
        plain = Arm(data)
    except (FileNotFoundError, ValueError) as error:
        raise FieldError(field_path(path, "model"),
                         "an existing .urdf or .sdf file or a package:// URL", config.model
                         ) from error
    if not config.base_frame:
        raise FieldError(field_path(path, "base_frame"), f"a frame of {config.model}", "")
    try:
        probe = plain.parse()
    except RuntimeError as error:
        message = str(error).splitlines()[0]
        if f"'{config.base_frame}'" in message:
            raise FieldError(field_path(path, "base_frame"), f"a frame of {config.model}",
                             config.base_frame) from None
        raise FieldError(field_path(path, "model"), f"a model file Drake can parse ({message})",
                         config.model) from None
    for name in ("flange_frame", "elbow_body"):
        value = getattr(config, name)
        exists = probe.HasBodyNamed(value) if name == "elbow_body" else probe.HasFrameNamed(value)
        if not value or not exists:
            kind = "a body" if name == "elbow_body" else "a frame"
            raise FieldError(field_path(path, name), f"{kind} of {config.model}", value)
    try:
        plain.check_structure()
    except ValueError as error:
        raise FieldError(field_path(path, "model"), str(error), config.model) from None
    n = plain.num_joints
    check_vector(field_path(path, "elbow_push_point"), config.elbow_push_point, 3, unit="m")
    for name, low, low_open in (("velocity_limits", 0.0, True), ("effort_limits", 0.0, True),
                                ("friction_viscous", 0.0, False), ("friction_coulomb", 0.0, False)):
        if getattr(config, name):
            check_vector(field_path(path, name), getattr(config, name), n, low, low_open=low_open)
    if bool(config.friction_viscous) != bool(config.friction_coulomb):
        raise FieldError(field_path(path, "friction_coulomb"),
                         "given together with friction_viscous (both or neither)",
                         config.friction_coulomb)
    if config.q0:
        check_posture(field_path(path, "q0"), config.q0, plain.limits)
    def as_tuple(values) -> tuple[float, ...]:
        return tuple(float(x) for x in values)

    return Arm(dataclasses.replace(
        data, elbow_push_point=as_tuple(config.elbow_push_point), default_q0=as_tuple(config.q0),
        velocity_limits=as_tuple(config.velocity_limits), effort_limits=as_tuple(config.effort_limits),
        friction_viscous=as_tuple(config.friction_viscous),
        friction_coulomb=as_tuple(config.friction_coulomb)))
