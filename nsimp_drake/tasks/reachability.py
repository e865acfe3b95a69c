"""Checks that the path a scenario asks for can be followed, before simulating it.

- Every waypoint pose is reachable within the joint limits (`check_poses_reachable`, by IK).
- The sampled path keeps a margin from singular configurations, and its joint speeds stay
  within the velocity limits (`check_sampled_path`). The joint motion is the path resolved
  by differential IK at the checks' sample period (the baselines' joint reference, made
  by the diagram builder), so the check sees the path between the waypoints too. The
  singularity measure is the one the controller's damping uses, σ_min(J B^-1/2)
  (`control.singularity`): a path that dips below the margin would make the hand lag.
"""

# No `from __future__ import annotations`: yaml_load_typed reads real annotation types.
from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame
from pydrake.solvers import Solve

from nsimp_drake.arms.dynamics import ArmDynamics
from nsimp_drake.control.limits import JointLimits
from nsimp_drake.control.singularity import task_conditioning
from nsimp_drake.validation import FieldError, Verbatim, check_flag, check_number, field_path

__all__ = ["PathChecksConfig", "check_poses_reachable", "check_sampled_path", "solve_pose_ik"]


@dataclass
class PathChecksConfig:
    """The checks of the path before simulating it (module docstring), all on by default."""

    # The smallest σ_min(J B^-1/2) allowed along the sampled path, the singularity measure of
    # the controller's damping (controller.singularity.threshold has the same default); 0
    # turns the check off (e.g. to watch the damped law at a singularity).
    singularity_margin: float = 0.1
    # Refuse a path whose joint speeds exceed the arm's velocity limits.
    joint_velocities: bool = True
    # The fraction of each velocity limit the path may use, in (0, 1].
    joint_velocity_fraction: float = 1.0
    # The step of the differential IK that samples the path's joint motion [s], in (0, 0.01].
    sample_period_s: float = 0.01

    def validate(self, path: str = "checks") -> None:
        """Raises FieldError naming the field and its allowed range."""
        check_number(field_path(path, "singularity_margin"), self.singularity_margin, 0.0)
        check_flag(field_path(path, "joint_velocities"), self.joint_velocities)
        check_number(field_path(path, "joint_velocity_fraction"), self.joint_velocity_fraction,
                     0.0, 1.0, low_open=True)
        check_number(field_path(path, "sample_period_s"), self.sample_period_s, 0.0, 0.01,
                     low_open=True, unit="s")


def solve_pose_ik(plant: MultibodyPlant, frame_E: Frame, X_WEd: RigidTransform, q_guess: np.ndarray,
                  position_tolerance_m: float = 1e-4, angle_tolerance_rad: float = 1e-3,
                  position_only: bool = False) -> np.ndarray | None:
    """Joint positions [rad] within the limits that put E at X_WEd (at its position only,
    with `position_only`), or None if none is found."""
    ik = InverseKinematics(plant, with_joint_limits=True)
    p = X_WEd.translation()
    ik.AddPositionConstraint(frame_E, np.zeros(3), plant.world_frame(),
                             p - position_tolerance_m, p + position_tolerance_m)
    if not position_only:
        ik.AddOrientationConstraint(frame_E, RigidTransform().rotation(), plant.world_frame(),
                                    X_WEd.rotation(), angle_tolerance_rad)
    q = ik.q()
    ik.prog().AddQuadraticErrorCost(np.eye(len(q_guess)), q_guess, q)
    result = Solve(ik.prog(), q_guess)
    return result.GetSolution(q) if result.is_success() else None


def check_poses_reachable(plant: MultibodyPlant, frame_E: Frame, poses: list[RigidTransform],
                          q_start: np.ndarray, field_name: str = "trajectory",
                          position_only: bool = False) -> list[np.ndarray]:
    """Solves IK for each pose in turn, seeding each from the last; raises FieldError if one fails.

    With `position_only` (a position-only task) only the positions must be reachable.
    Returns one joint configuration per pose.
    """
    solutions = []
    q_guess = np.asarray(q_start, float)
    for k, X_WEd in enumerate(poses):
        q = solve_pose_ik(plant, frame_E, X_WEd, q_guess, position_only=position_only)
        if q is None:
            raise FieldError(field_name, "a path of poses the arm reaches within its joint limits",
                             Verbatim(f"pose {k} at p_WE = {np.round(X_WEd.translation(), 4).tolist()} m"),
                             "unreachable")
        solutions.append(q)
        q_guess = q
    return solutions


def check_sampled_path(dynamics: ArmDynamics, poses, times: np.ndarray, q: np.ndarray,
                       v: np.ndarray, m: int, config: PathChecksConfig, limits: JointLimits,
                       joint_names: list[str], field_name: str = "trajectory") -> None:
    """Refuses, with a FieldError naming `field_name`, a sampled joint path that comes within
    `config.singularity_margin` of a singular configuration or exceeds the velocity limits.

    `times` (K,) [s], `q` (K, n) [rad] and `v` (K, n) [rad/s] sample the joint motion that
    follows the path; `poses(k)` is the desired pose of E at sample k (for the message);
    `m` is the task size (6 pose, 3 position); `limits` and `joint_names` are the arm's
    (`Arm.limits`, `Arm.joint_names()`). The message names the time, the pose, the joint
    and the margin.
    """
    config.validate()
    if config.singularity_margin > 0.0:
        B, J = dynamics.mass_matrices_and_jacobians(q)  # one context update per sample
        sigma = task_conditioning(J[:, :m], np.linalg.inv(B))
        inside = np.flatnonzero(sigma < config.singularity_margin)
        if inside.size:
            k, worst = int(inside[0]), int(np.argmin(sigma))
            raise FieldError(
                field_name,
                f"a path that keeps σ_min(J B^-1/2) >= {config.singularity_margin:g} away from "
                "singular configurations (checks.singularity_margin; 0 turns the check off)",
                Verbatim(f"σ_min = {sigma[k]:.4g} at t = {times[k]:.3f} s"),
                f"p_WE = {np.round(poses(k).translation(), 4).tolist()} m, q = "
                f"{np.round(q[k], 3).tolist()} rad; σ_min falls to {sigma[worst]:.3g} at "
                f"t = {times[worst]:.3f} s")
    if config.joint_velocities:
        speeds = limits.velocity
        fraction = np.abs(v) / speeds
        k, i = np.unravel_index(int(np.argmax(fraction)), fraction.shape)
        if fraction[k, i] > config.joint_velocity_fraction:
            raise FieldError(
                field_name,
                f"a path whose joint speeds stay within {100 * config.joint_velocity_fraction:g} % "
                "of the arm's velocity limits (checks.joint_velocity_fraction)",
                Verbatim(f"{joint_names[i]} at {100 * fraction[k, i]:.1f} % of its limit"),
                f"{abs(v[k, i]):.4g} rad/s against {speeds[i]:.4g} rad/s, at t = {times[k]:.3f} s, "
                f"p_WE = {np.round(poses(k).translation(), 4).tolist()} m")
