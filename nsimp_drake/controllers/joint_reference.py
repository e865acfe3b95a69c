"""A joint reference q_ref(t) made from an end-effector trajectory by differential IK.

The joint-space baselines (PID, inverse dynamics) track joints, not a pose. Their
reference comes from the same end-effector trajectory as the task-space controllers:

    q̇ = J⁺_λ (V_d + k_task e_t) + N k_posture (q_d − q),     q(0) = q0,

with V_d = [ṗ_d; ω_d] (linear first, exact, from `trajectory.sample(t)`), the pose error
e_t = [p_d − p; e_o] (`orientation_error`, whose rate is ω_d − ω near zero), the damped
least-squares inverse J⁺_λ = Jᵀ (J Jᵀ + λ² I)⁻¹ and the orthogonal projector onto null(J)
N = I − J⁺ J of the kinematic (Moore–Penrose) pseudo-inverse. With λ → 0 the pose error
obeys ė_t = −k_task e_t, so the feedback removes the integration drift, and the posture
term moves the arm toward q_d without moving the hand: the same posture preference in the
null space as the null-space impedance controller, as a first-order pull.

It is integrated with RK4 at `step_s`; the knots (t_k, q_k, q̇_k = f(t_k, q_k)) make a
C¹ cubic Hermite `PiecewisePolynomial` q_ref(t); q̇_ref and q̈_ref are its derivatives
(q̈_ref is piecewise linear, continuous to O(step²)).
Feed it to a diagram with Drake's `TrajectorySource(q_ref, output_derivative_order=k)`,
which outputs [q_ref; q̇_ref] for k = 1 and [q_ref; q̇_ref; q̈_ref] for k = 2 (derivatives
are zero, and q_ref holds its last value, past `end_time`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from nsimp_drake.arms.dynamics import ArmDynamics
from nsimp_drake.control.model_terms import linear_first
from nsimp_drake.control.orientation import orientation_error
from nsimp_drake.controllers.configs import JointReferenceConfig

__all__ = ["JointReference", "make_joint_reference", "joint_reference_from_knots",
           "differential_ik_velocity"]


@dataclass(frozen=True)
class JointReference:
    """q_ref(t), q̇_ref(t), q̈_ref(t) on [0, end_time] and the knots they were built from."""

    q: PiecewisePolynomial  # q_ref(t) [rad], n × 1, cubic Hermite
    q_dot: PiecewisePolynomial  # q̇_ref(t) [rad/s], derivative of q
    q_ddot: PiecewisePolynomial  # q̈_ref(t) [rad/s²], second derivative of q
    times: np.ndarray  # knot times [s], (K,)
    q_knots: np.ndarray  # q at the knots [rad], (K, n)
    v_knots: np.ndarray  # q̇ at the knots [rad/s], (K, n)
    config: JointReferenceConfig

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.q_knots.shape[1])

    def end_time(self) -> float:
        """Last knot time [s]; past it q_ref holds and its derivatives are zero in a TrajectorySource."""
        return float(self.times[-1])

    def state_source(self) -> TrajectorySource:
        """A TrajectorySource outputting [q_ref; q̇_ref] (2n)."""
        return TrajectorySource(self.q, output_derivative_order=1)

    def state_and_acceleration_source(self) -> TrajectorySource:
        """A TrajectorySource outputting [q_ref; q̇_ref; q̈_ref] (3n)."""
        return TrajectorySource(self.q, output_derivative_order=2)

    def task_errors(self, trajectory, dynamics: ArmDynamics, times: np.ndarray | None = None
                    ) -> tuple[np.ndarray, np.ndarray]:
        """(‖p_d − p(q_ref)‖ [m], rotation angle of R_d R(q_ref)ᵀ [rad]) at `times`.

        By default the knots and the midpoints between them (where the Hermite
        interpolation error is largest).
        """
        if times is None:
            times = np.sort(np.concatenate((self.times, 0.5 * (self.times[1:] + self.times[:-1]))))
        position = np.empty(len(times))
        angle = np.empty(len(times))
        for k, t in enumerate(times):
            desired = trajectory.sample(t)
            X_WE = dynamics.pose(self.q.value(t).ravel())
            position[k] = np.linalg.norm(desired.p_WE - X_WE.translation())
            e_o = orientation_error(desired.R_WE, X_WE.rotation())
            angle[k] = 2.0 * np.arcsin(min(1.0, 0.5 * np.linalg.norm(e_o)))
        return position, angle

    def max_position_error_m(self, trajectory, dynamics: ArmDynamics) -> float:
        """Max over knots and midpoints of ‖p_d − p(q_ref)‖ [m]: how accurate the reference is."""
        return float(np.max(self.task_errors(trajectory, dynamics)[0]))


def differential_ik_velocity(dynamics: ArmDynamics, trajectory, t: float, q: np.ndarray,
                             q_d: np.ndarray, config: JointReferenceConfig,
                             task_dimension: int = 6, desired=None,
                             compiled: bool = True) -> np.ndarray:
    """q̇ = J⁺_λ (V_d + k_task e_t) + N k_posture (q_d − q) at (t [s], q [rad]) [rad/s], on
    the first `task_dimension` rows (6 the pose, 3 the position only).

    `desired` is `trajectory.sample(t)` if already sampled. With `compiled` (and an arm with
    a table, `ArmDynamics.tree`) the formula runs in `control.differential_ik_kernel`;
    otherwise in numpy on the plant, the same numbers to rounding.
    """
    if desired is None:
        desired = trajectory.sample(t)
    if compiled and dynamics.tree is not None:
        # Imported here: numba loads in a second, and only a reference to compute needs it.
        from nsimp_drake.control.differential_ik_kernel import differential_ik_rate
        return differential_ik_rate(
            dynamics.tree, q, q_d, desired.p_WE, desired.R_WE.matrix(),
            linear_first(desired.V_WE), config.task_feedback_gain, config.posture_gain,
            config.damping, task_dimension)
    X_WE = dynamics.pose(q)
    m = task_dimension
    J = dynamics.jacobian(q)[:m]
    e_t = np.concatenate((desired.p_WE - X_WE.translation(),
                          orientation_error(desired.R_WE, X_WE.rotation())))
    V_cmd = (linear_first(desired.V_WE) + config.task_feedback_gain * e_t)[:m]
    U, S, Vt = np.linalg.svd(J)
    lam2 = config.damping**2
    J_pinv_damped = Vt[:m].T @ np.diag(S / (S**2 + lam2)) @ U.T
    row_space = Vt[:m]
    posture = config.posture_gain * (q_d - q)
    null_motion = posture - row_space.T @ (row_space @ posture)  # N = I − J⁺ J = I − V_m V_mᵀ
    return J_pinv_damped @ V_cmd + null_motion


def make_joint_reference(trajectory, dynamics: ArmDynamics, q0, q_d,
                         config: JointReferenceConfig, end_time: float,
                         task_dimension: int = 6) -> JointReference:
    """Integrates the differential IK (module docstring) along `trajectory` from q0 at t = 0.

    Args:
      trajectory: anything with `sample(t)` returning a PoseSample (p_WE, R_WE, V_WE, A_WE;
        V_WE Drake-ordered [ω; v]), e.g. a WaypointPoseTrajectory starting at X_WE(q0).
        Where it also has a vectorized `sample_many(times)` (as WaypointPoseTrajectory) and
        the arm a model table (`ArmDynamics.tree`), the whole RK4 runs in one compiled call.
      dynamics: the kinematic model (its joint limits are checked).
      q0: initial joint positions [rad], (n,).
      q_d: preferred posture [rad], (n,).
      config: the differential-IK settings (validated here).
      end_time: the reference covers [0, end_time] [s]; use at least the simulated duration.
      task_dimension: 6 follows the pose, 3 the position only.

    Raises:
      ValueError: for a bad argument, or if q_ref leaves the joint position limits (the
        message names the joint and the first time it does).
    """
    config.validate()
    n = dynamics.n
    q0 = np.asarray(q0, float).reshape(-1)
    q_d = np.asarray(q_d, float).reshape(-1)
    for name, value in (("q0", q0), ("q_d", q_d)):
        if value.shape != (n,) or not np.all(np.isfinite(value)):
            raise ValueError(f"{name} must have {n} finite entries [rad], got {value}")
    if not (np.isfinite(end_time) and end_time > 0.0):
        raise ValueError(f"end_time must be > 0 [s], got {end_time}")

    h_nominal = config.step_s
    steps = max(1, int(np.ceil(end_time / h_nominal - 1e-9)))
    times = np.linspace(0.0, steps * h_nominal, steps + 1)
    if dynamics.tree is not None and hasattr(trajectory, "sample_many"):
        q_knots, v_knots = _compiled_path(trajectory, dynamics, times, q0, q_d, config,
                                          task_dimension)
    else:
        q_knots, v_knots = _stepped_path(trajectory, dynamics, times, q0, q_d, config,
                                         task_dimension)
    if not np.all(np.isfinite(q_knots)):
        raise ValueError("the differential IK diverged (non-finite q_ref); check the trajectory")

    _check_limits(dynamics, times, q_knots)
    return joint_reference_from_knots(times, q_knots, v_knots, config)


def _compiled_path(trajectory, dynamics: ArmDynamics, times: np.ndarray, q0: np.ndarray,
                   q_d: np.ndarray, config: JointReferenceConfig, task_dimension: int
                   ) -> tuple[np.ndarray, np.ndarray]:
    """`_stepped_path` in one compiled call (`differential_ik_kernel.differential_ik_path`),
    on the trajectory sampled at once (its `sample_many`: the same poses to rounding)."""
    # Imported here: numba loads in a second, and only a reference to compute needs it.
    from nsimp_drake.control.differential_ik_kernel import differential_ik_path
    steps = np.diff(times)
    # Per step, as `_stepped_path` samples: t, t + h/2 (k2 and k3), t + h (k4); then the end.
    sample_times = np.append(np.column_stack((times[:-1], times[:-1] + 0.5 * steps,
                                              times[:-1] + steps)).ravel(), times[-1])
    desired = trajectory.sample_many(sample_times)
    return differential_ik_path(
        dynamics.tree, times, q0, q_d, desired.p_WE, desired.R_WE,
        linear_first(desired.V_WE, axis=1), config.task_feedback_gain, config.posture_gain,
        config.damping, task_dimension)


def _stepped_path(trajectory, dynamics: ArmDynamics, times: np.ndarray, q0: np.ndarray,
                  q_d: np.ndarray, config: JointReferenceConfig, task_dimension: int
                  ) -> tuple[np.ndarray, np.ndarray]:
    """The knots (q, q̇) of RK4 over `times` from q0, one differential-IK call per stage."""
    n = q0.size
    q_knots = np.empty((times.size, n))
    v_knots = np.empty((times.size, n))

    def f(t: float, q: np.ndarray, desired=None) -> np.ndarray:
        return differential_ik_velocity(dynamics, trajectory, t, q, q_d, config, task_dimension,
                                        desired)

    q = q0.copy()
    k1 = f(times[0], q)
    for k in range(times.size - 1):
        t, h = times[k], times[k + 1] - times[k]
        q_knots[k], v_knots[k] = q, k1
        middle = trajectory.sample(t + 0.5 * h)  # k2 and k3 are both at t + h/2
        k2 = f(t + 0.5 * h, q + 0.5 * h * k1, middle)
        k3 = f(t + 0.5 * h, q + 0.5 * h * k2, middle)
        k4 = f(t + h, q + h * k3)
        q = q + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        k1 = f(times[k + 1], q)
    q_knots[-1], v_knots[-1] = q, k1
    return q_knots, v_knots


def joint_reference_from_knots(times: np.ndarray, q_knots: np.ndarray, v_knots: np.ndarray,
                               config: JointReferenceConfig) -> JointReference:
    """The reference through the knots (t_k [s], q_k [rad], q̇_k [rad/s]), (K,), (K, n), (K, n).

    What `make_joint_reference` returns for the knots it integrated: the same knots give
    the same reference (e.g. knots read back from a cache).
    """
    q_ref = PiecewisePolynomial.CubicHermite(times, q_knots.T, v_knots.T)
    return JointReference(q=q_ref, q_dot=q_ref.derivative(1), q_ddot=q_ref.derivative(2),
                          times=times, q_knots=q_knots, v_knots=v_knots, config=config)


def _check_limits(dynamics: ArmDynamics, times: np.ndarray, q_knots: np.ndarray) -> None:
    plant = dynamics.plant
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    outside = (q_knots < lower) | (q_knots > upper)
    if not np.any(outside):
        return
    k, i = np.argwhere(outside)[np.argmin(np.argwhere(outside)[:, 0])]
    names = {plant.get_joint(index).position_start(): plant.get_joint(index).name()
             for index in plant.GetJointIndices() if plant.get_joint(index).num_positions() == 1}
    name = names.get(int(i), f"#{i}")
    raise ValueError(
        f"the joint reference leaves the limits of joint {i} ({name}) at t = {times[k]:.3f} s: "
        f"q = {q_knots[k, i]:.4f} rad, limits [{lower[i]:.4f}, {upper[i]:.4f}] rad"
    )
