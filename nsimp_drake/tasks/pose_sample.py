"""A desired pose of E with its first two time derivatives: what every trajectory samples."""

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

__all__ = ["PoseSample", "PoseSamples", "sample_poses"]


@dataclass(frozen=True, eq=False)
class PoseSample:
    """The desired pose of E and its first two time derivatives at one time.

    Attributes:
        p_WE: (3,) position of E in W [m].
        R_WE: orientation of E in W (pydrake RotationMatrix).
        V_WE: (6,) spatial velocity [w_WE (rad/s); v_WE (m/s)], expressed in W.
        A_WE: (6,) time derivative of V_WE [alpha (rad/s^2); a (m/s^2)],
            expressed in W (that is, w_dot and p_ddot).

    ``eq=False``: comparing numpy arrays with ``==`` gives no single bool, so
    instances compare by identity. Compare the fields explicitly instead.
    """

    p_WE: np.ndarray
    R_WE: RotationMatrix
    V_WE: np.ndarray
    A_WE: np.ndarray

    def X_WE(self) -> RigidTransform:
        """The pose as a RigidTransform (R_WE, p_WE)."""
        return RigidTransform(self.R_WE, self.p_WE)


@dataclass(frozen=True, eq=False)
class PoseSamples:
    """`PoseSample` at k times, as arrays: p_WE (k, 3) [m], R_WE (k, 3, 3) (rotation
    matrices), V_WE and A_WE (k, 6), Drake-ordered [ω; v] and [α; a] in W."""

    p_WE: np.ndarray
    R_WE: np.ndarray
    V_WE: np.ndarray
    A_WE: np.ndarray


def sample_poses(trajectory, times) -> PoseSamples:
    """`trajectory.sample(t)` at each of `times` [s] (k,), as arrays.

    Uses the trajectory's vectorized `sample_many(times)` when it has one (the same values
    to rounding), else samples one time after another.
    """
    times = np.atleast_1d(np.asarray(times, float))
    if hasattr(trajectory, "sample_many"):
        return trajectory.sample_many(times)
    samples = [trajectory.sample(t) for t in times]
    return PoseSamples(np.array([s.p_WE for s in samples]).reshape(-1, 3),
                       np.array([s.R_WE.matrix() for s in samples]).reshape(-1, 3, 3),
                       np.array([s.V_WE for s in samples]).reshape(-1, 6),
                       np.array([s.A_WE for s in samples]).reshape(-1, 6))
