"""Differential-IK joint references, cached across runs and processes: the joint-space
baselines' reference, and the path every run's pre-simulation check samples.

`make_joint_reference` integrates the differential IK along the whole task (1.3 s compiled,
8 s in numpy, for the 25.5 s seed benchmark); every joint-space run of a comparison needs one, and every
run's path check samples one. The result depends only on what the key below holds, so it
is computed once and kept:

- in this process, in a dict;
- on disk, in `cache_dir()/joint_reference/<sha256 of the key>.npz` (its knots and the key
  itself, checked on reading). A file is written to a temporary name and renamed, so a
  reader never sees half of one, and processes racing on the same key each write a whole,
  identical file.

The key holds the arm (its settings and the bytes of its model file), the trajectory (its
settings, its class and its waypoint poses, which fix the start pose X_WE(q0)), q0, q_d,
the tool point, the controller's model payload, the differential-IK settings, the end time
and the task dimension, the bytes of the project's model files in `models/`, the sources
of the layers the computation runs on (`validation`, `control`, `arms`, `controllers`,
`tasks`), and the numpy and Drake versions. A hit returns the stored knots through
`joint_reference_from_knots`: the identical reference.

`NSIMP_DRAKE_CACHE_DIR` sets the cache folder; empty turns the disk cache off. Otherwise
it is `$XDG_CACHE_HOME/nsimp_drake`, or `~/.cache/nsimp_drake`; never the source tree.
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import os
import tempfile
import warnings
from functools import cache
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

from nsimp_drake.arms.dynamics import ArmDynamics
from nsimp_drake.arms.model_file import MODELS_DIR
from nsimp_drake.controllers.configs import JointReferenceConfig
from nsimp_drake.controllers.joint_reference import (
    JointReference,
    joint_reference_from_knots,
    make_joint_reference,
)
from nsimp_drake.experiments.scenario import Scenario

__all__ = ["cache_dir", "joint_reference", "joint_reference_key"]

CACHE_DIR_VARIABLE = "NSIMP_DRAKE_CACHE_DIR"
_SOURCE_LAYERS = ("control", "arms", "controllers", "tasks")
_IN_PROCESS: dict[str, JointReference] = {}


def cache_dir() -> Path | None:
    """The cache folder (see the module docstring), or None when the disk cache is off."""
    configured = os.environ.get(CACHE_DIR_VARIABLE)
    if configured is not None:
        return Path(configured).expanduser() if configured else None
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base).expanduser() / "nsimp_drake"


@cache
def _code_and_model_digest() -> str:
    """sha256 of the model files, the sources of the layers the reference runs on, and versions."""
    package = Path(__file__).resolve().parents[1]
    files = [package / "validation.py"]
    for layer in _SOURCE_LAYERS:
        files += sorted((package / layer).glob("*.py"))
    files += sorted(path for path in MODELS_DIR.rglob("*") if path.is_file())
    digest = hashlib.sha256()
    for path in files:
        digest.update(str(path.relative_to(package.parent)).encode() + b"\0" + path.read_bytes())
    for distribution in ("numpy", "drake"):
        digest.update(f"{distribution}=={importlib.metadata.version(distribution)}".encode())
    return digest.hexdigest()


def joint_reference_key(scenario: Scenario, q0: np.ndarray, trajectory,
                        config: JointReferenceConfig | None = None, end_time: float | None = None,
                        task_dimension: int = 6) -> str:
    """The text that fixes a differential-IK joint reference of `scenario` (the arguments and
    their defaults as in `joint_reference`)."""
    config = scenario.controller.reference if config is None else config
    end_time = scenario.duration_s if end_time is None else end_time
    poses = np.array([X.GetAsMatrix34() for X in trajectory.waypoint_poses()])
    model = scenario.load_arm().path
    return "\n".join((
        "arm: " + yaml_dump_typed(scenario.arm),
        f"arm model {model}: {hashlib.sha256(model.read_bytes()).hexdigest()}",
        f"trajectory: {type(trajectory).__name__}", yaml_dump_typed(scenario.trajectory),
        f"waypoint poses: {poses.tobytes().hex()}",
        f"q0: {np.asarray(q0, float).tobytes().hex()}",
        f"q_d: {np.asarray(scenario.preferred_posture(), float).tobytes().hex()}",
        f"p_FE_F: {np.asarray(scenario.p_FE_F, float).tobytes().hex()}",
        "model payload: " + yaml_dump_typed(scenario.controller.model_payload),
        "reference: " + yaml_dump_typed(config),
        f"end time: {float(end_time).hex()}, task dimension: {int(task_dimension)}",
        f"code and models: {_code_and_model_digest()}"))


def joint_reference(scenario: Scenario, dynamics: ArmDynamics, q0: np.ndarray, trajectory,
                    config: JointReferenceConfig | None = None, end_time: float | None = None,
                    task_dimension: int = 6) -> JointReference:
    """`make_joint_reference` along `scenario`'s task, cached.

    By default the joint-space baseline's reference: `config` is then
    `scenario.controller.reference` and `end_time` [s] the run's duration. The path check
    before a run passes its own sampling and task dimension.
    """
    config = scenario.controller.reference if config is None else config
    end_time = scenario.duration_s if end_time is None else end_time
    key = joint_reference_key(scenario, q0, trajectory, config, end_time, task_dimension)
    if key in _IN_PROCESS:
        return _IN_PROCESS[key]
    folder = cache_dir()
    path = None if folder is None else (
        folder / "joint_reference" / f"{hashlib.sha256(key.encode()).hexdigest()}.npz")
    reference = None if path is None else _read(path, key, config)
    if reference is None:
        reference = make_joint_reference(trajectory, dynamics, q0, scenario.preferred_posture(),
                                         config, end_time=end_time, task_dimension=task_dimension)
        if path is not None:
            _write(path, key, reference)
    _IN_PROCESS[key] = reference
    return reference


def _read(path: Path, key: str, config) -> JointReference | None:
    try:
        with np.load(path) as stored:
            if str(stored["key"]) != key:
                return None
            return joint_reference_from_knots(stored["times"], stored["q_knots"],
                                              stored["v_knots"], config)
    except (OSError, ValueError, KeyError):  # absent, unreadable or not ours: compute it
        return None


def _write(path: Path, key: str, reference: JointReference) -> None:
    temporary = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        descriptor, temporary = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with os.fdopen(descriptor, "wb") as stream:
            np.savez(stream, key=np.array(key), times=reference.times, q_knots=reference.q_knots,
                     v_knots=reference.v_knots)
        os.replace(temporary, path)
    except OSError as error:  # only the next run pays: it computes the reference again
        warnings.warn(f"joint reference not cached in {path.parent}: {error}", stacklevel=3)
        if temporary is not None:
            Path(temporary).unlink(missing_ok=True)
