"""Checks that the poses a scenario asks for are reachable, before simulating them."""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame
from pydrake.solvers import Solve

from nsimp_drake.validation import FieldError, Verbatim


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
