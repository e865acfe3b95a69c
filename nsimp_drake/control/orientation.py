"""Orientation error whose rate matches ω_d − ω_e, with its Lyapunov potential.

The seed defines `R_ε = R_dᵀ R_e` and `ω_ε = ω_e − ω_d`, the opposite sign of its
position error rate `ṗ_ε = ṗ_d − ṗ_e`. We use the world-frame error rotation
`R_ε = R_d R_eᵀ` with unit quaternion (η, ε), η ≥ 0 chosen to resolve the double
cover, and `e_o = 2 ε`. Then, exactly, `d/dt (4 (1 − η)) = e_oᵀ (ω_d − ω_e)` and
`ė_o = (η I − S(ε)) ω_d − (η I + S(ε)) ω_e`, which is `ω_d − ω_e` near zero error; so
`e_t = [p_d − p_e; e_o]` and `e_v = v_d − v` carry the same sign in both halves.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RotationMatrix


def error_quaternion(R_WEd: RotationMatrix, R_WE: RotationMatrix) -> np.ndarray:
    """Unit quaternion [η, εx, εy, εz] of R_d R_eᵀ, with η ≥ 0."""
    quaternion = (R_WEd @ R_WE.inverse()).ToQuaternion().wxyz()
    return -quaternion if quaternion[0] < 0.0 else quaternion


def orientation_error(R_WEd: RotationMatrix, R_WE: RotationMatrix) -> np.ndarray:
    """e_o = 2 ε [rad near zero]: 2 sin(θ/2) times the axis of R_d R_eᵀ, θ ∈ [0, π]."""
    return 2.0 * error_quaternion(R_WEd, R_WE)[1:]


def orientation_potential(R_WEd: RotationMatrix, R_WE: RotationMatrix, stiffness: float) -> float:
    """V_o = 4 k_o (1 − η) [J for k_o in N m/rad]: V̇_o = k_o e_oᵀ (ω_d − ω_e)."""
    return 4.0 * stiffness * (1.0 - error_quaternion(R_WEd, R_WE)[0])


def axis_angle_matrices(axes: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """exp(θ [k]×) (k, 3, 3) for unit axes (k, 3) and angles θ (k,) [rad], by Rodrigues'
    formula in the arrangement of Eigen's AngleAxis::toRotationMatrix."""
    sin_axis, c = np.sin(angles)[:, None] * axes, np.cos(angles)
    R = ((1.0 - c)[:, None] * axes)[:, :, None] * axes[:, None, :]  # (1 − c) k kᵀ
    R[:, [0, 1, 2], [0, 1, 2]] += c[:, None]
    for row, column, sign, component in ((0, 1, -1, 2), (0, 2, 1, 1), (1, 2, -1, 0)):
        R[:, row, column] += sign * sin_axis[:, component]
        R[:, column, row] -= sign * sin_axis[:, component]
    return R


def quaternions(R: np.ndarray) -> np.ndarray:
    """Unit quaternions [w, x, y, z] (k, 4), w ≥ 0, of rotation matrices R (k, 3, 3): what
    RotationMatrix.ToQuaternion gives, for a stack.

    Each comes from the largest of 4w², 4x², 4y², 4z² (read off the trace and the
    diagonal), so it is accurate to rounding at every angle.
    """
    trace = R[:, 0, 0] + R[:, 1, 1] + R[:, 2, 2]
    # 4 × (w², x², y², z²), and the products 4 w x, ..., 4 y z from R's off-diagonal.
    squares = np.stack((1.0 + trace, 1.0 + 2.0 * R[:, 0, 0] - trace,
                        1.0 + 2.0 * R[:, 1, 1] - trace, 1.0 + 2.0 * R[:, 2, 2] - trace), axis=1)
    w_x, w_y, w_z = R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]
    x_y, x_z, y_z = R[:, 0, 1] + R[:, 1, 0], R[:, 0, 2] + R[:, 2, 0], R[:, 1, 2] + R[:, 2, 1]
    rows = np.stack((
        np.stack((squares[:, 0], w_x, w_y, w_z), axis=1),
        np.stack((w_x, squares[:, 1], x_y, x_z), axis=1),
        np.stack((w_y, x_y, squares[:, 2], y_z), axis=1),
        np.stack((w_z, x_z, y_z, squares[:, 3]), axis=1)), axis=1)  # row i = 4 q_i q
    largest = np.argmax(squares, axis=1)
    every = np.arange(len(R))
    quaternion = rows[every, largest] / np.sqrt(squares[every, largest])[:, None] / 2.0
    return np.where(quaternion[:, :1] < 0.0, -quaternion, quaternion)


def error_quaternions(R_WEd: np.ndarray, R_WE: np.ndarray) -> np.ndarray:
    """`error_quaternion` for stacks of rotation matrices (k, 3, 3): (k, 4), η ≥ 0."""
    return quaternions(R_WEd @ np.swapaxes(R_WE, -1, -2))


def orientation_errors(R_WEd: np.ndarray, R_WE: np.ndarray) -> np.ndarray:
    """`orientation_error` for stacks of rotation matrices (k, 3, 3): e_o (k, 3)."""
    return 2.0 * error_quaternions(R_WEd, R_WE)[:, 1:]
