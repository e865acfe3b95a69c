"""Systematic tuning of the decentralized joint PID baseline (no model, no gravity term).

Procedure (`tune_joint_pid`):

1. Effective inertia per joint: b_i = B_ii(q0), the diagonal of the mass matrix at the
   start posture, which in Drake includes the reflected rotor inertia (rotor inertia ×
   gear ratio², from the URDF's `drake:rotor_inertia` and `drake:gear_ratio`).
2. Pole placement for a bandwidth ω: treating joint i as b_i q̈ = τ, the PID loop
   b s³ + kd s² + kp s + ki = b (s + ω)³ (a triple real pole: critically damped, no
   overshoot) gives kp = 3 b ω², kd = 3 b ω, ki = b ω³.
3. Grid search over ω (`bandwidths`): each candidate runs a short tracking run (the first
   three waypoints of the default trajectory, one lap, 4 moves of 1.2 s: the same kind
   of motion as the benchmark) on the discrete plant at the control period, from rest at
   q0 with a zero integral. It records the RMS and peak ‖p_d − p_e‖ for t ≥ 1 s (as the
   scenario metrics do) and the peak commanded |τ_i| per joint.
   A candidate is feasible when
     - its commanded torque stays within `torque_margin` (90 %) of the effort limit of
       every joint (the limits of the model's joint actuators; note that Drake's discrete
       plant itself clips the actuation at those limits), and
     - it is robustly stable: the run stays finite, and the arm's sampled loop linearized
       at q0 — the full coupled mass matrix B(q0), not just its diagonal, the gravity
       stiffness ∂g/∂q (the PID has no gravity term), semi-implicit Euler at the period as
       the discrete plant steps — stays stable (spectral radius < 1) with `delay_steps`
       periods of delay. The default, 2, is a delay margin of twice the one-period delay
       of the `realistic` condition. (Single-joint analysis on b_i alone is not enough:
       the coupled loop loses stability first.)
4. Choice: the feasible ω with the smallest RMS error; among those within `rms_tolerance`
   (10 %) of it, the smallest ω (lower gains amplify sensor noise less). On a rigid,
   noiseless simulated arm, tracking keeps improving with ω, so what binds is the torque
   limit or the delay margin.

Each arm's tuned gains (`TUNED_PID_*` in its module under `arms/`, which `JointPidConfig`
uses when its gains are left empty) come from

    python -m nsimp_drake.experiments.pid_tuning --arm <name>

(its grid and result are recorded beside the gains). The tuning runs from the arm's
default posture with frame E 0.1 m beyond the flange.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from nsimp_drake.arms.arm import Arm
from nsimp_drake.arms.config import PRESETS, ArmPreset, default_arm, load_arm
from nsimp_drake.arms.dynamics import ArmDynamics
from nsimp_drake.arms.model_file import (
    add_end_effector_frame,
    add_flange_payload,
    make_arm_model_plant,
)
from nsimp_drake.arms.payload import PayloadConfig
from nsimp_drake.controllers.configs import JointReferenceConfig
from nsimp_drake.controllers.joint_pid_controller import make_joint_pid_diagram
from nsimp_drake.controllers.joint_reference import JointReference, make_joint_reference
from nsimp_drake.tasks.trajectories import (
    WaypointPoseTrajectory,
    WaypointTrajectoryConfig,
)

__all__ = [
    "DEFAULT_BANDWIDTHS_RAD_S",
    "PidTrial",
    "PidTuningResult",
    "gravity_stiffness",
    "sampled_loop_spectral_radius",
    "pole_placement_gains",
    "tracking_run",
    "tune_joint_pid",
    "tuning_trajectory_config",
]

DEFAULT_BANDWIDTHS_RAD_S = (10.0, 15.0, 20.0, 30.0, 40.0, 60.0, 80.0, 120.0)
DEFAULT_P_FE_F = [0.0, 0.0, 0.1]


def pole_placement_gains(inertia: np.ndarray, bandwidth: float
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(kp, ki, kd) placing the three poles of b s³ + kd s² + kp s + ki at −ω, per joint.

    `inertia` b (n,) [kg m²], `bandwidth` ω [rad/s]; kp [N m/rad], ki [N m/(rad s)],
    kd [N m s/rad].
    """
    b = np.asarray(inertia, float)
    w = float(bandwidth)
    return 3.0 * b * w**2, b * w**3, 3.0 * b * w


def sampled_loop_spectral_radius(mass_matrix: np.ndarray, kp: np.ndarray, ki: np.ndarray,
                                 kd: np.ndarray, period: float, delay_steps: int = 0,
                                 gravity_stiffness: np.ndarray | None = None) -> float:
    """Spectral radius of the arm's sampled, decentralized PID loop linearized at a posture.

    The arm B δq̈ = τ − G δq (B the full, coupled mass matrix, G = ∂g/∂q the gravity
    stiffness; the PID has no gravity term) steps like the discrete plant (semi-implicit
    Euler): v⁺ = v + h B⁻¹ (τ − G q), q⁺ = q + h v⁺, with the integral I⁺ = I − h q (exact
    for a held q), and τ_k = −kp q − kd v + ki I evaluated `delay_steps` periods late.
    Below 1 means stable. Gains (n,) [N m/rad, N m/(rad s), N m s/rad], period h [s].
    """
    B = np.asarray(mass_matrix, float)
    n = B.shape[0]
    h = float(period)
    Binv = np.linalg.inv(B)
    G = np.zeros((n, n)) if gravity_stiffness is None else np.asarray(gravity_stiffness, float)
    I, Z = np.eye(n), np.zeros((n, n))
    A = np.block([[I - h * h * Binv @ G, h * I, Z], [-h * Binv @ G, I, Z], [-h * I, Z, I]])
    Bu = np.vstack((h * h * Binv, h * Binv, Z))
    K = np.hstack((-np.diag(kp), -np.diag(kd), np.diag(ki)))
    d = int(delay_steps)
    size = 3 * n * (d + 1)
    M = np.zeros((size, size))
    M[:3 * n, :3 * n] = A
    M[:3 * n, 3 * n * d:3 * n * (d + 1)] += Bu @ K
    for j in range(d):  # shift the history: s_(k-j) -> slot j+1
        M[3 * n * (j + 1):3 * n * (j + 2), 3 * n * j:3 * n * (j + 1)] = np.eye(3 * n)
    return float(np.max(np.abs(np.linalg.eigvals(M))))


def gravity_stiffness(dynamics: ArmDynamics, q: np.ndarray, step: float = 1e-6) -> np.ndarray:
    """G = ∂g/∂q at q [N m/rad], by central differences."""
    q = np.asarray(q, float)
    columns = []
    for i in range(len(q)):
        dq = np.zeros_like(q)
        dq[i] = step
        columns.append((dynamics.gravity(q + dq) - dynamics.gravity(q - dq)) / (2.0 * step))
    return np.column_stack(columns)


def tuning_trajectory_config() -> WaypointTrajectoryConfig:
    """The tuning run's motion: the first 3 default waypoints, one lap (4 moves of 1.2 s)."""
    config = WaypointTrajectoryConfig()
    return WaypointTrajectoryConfig(waypoints=config.waypoints[:3], laps=1)


@dataclass
class PidTrial:
    """One grid point of the tuning."""

    bandwidth_rad_s: float  # ω [rad/s]
    kp: np.ndarray  # [N m/rad], (n,)
    ki: np.ndarray  # [N m/(rad s)], (n,)
    kd: np.ndarray  # [N m s/rad], (n,)
    rms_position_error_m: float  # over t ≥ metrics_start_s [m]
    peak_position_error_m: float  # over t ≥ metrics_start_s [m]
    torque_ratio: float  # max_i max_t |τ_i| / effort_i of the command [-]
    spectral_radius: float  # of the coupled sampled loop with the delay margin [-]
    feasible: bool  # torque within margin and stable


@dataclass
class PidTuningResult:
    """The chosen gains and the whole grid."""

    bandwidth_rad_s: float  # chosen ω [rad/s]
    kp: np.ndarray  # [N m/rad], (n,), rounded to 3 significant digits
    ki: np.ndarray  # [N m/(rad s)], (n,)
    kd: np.ndarray  # [N m s/rad], (n,)
    inertia: np.ndarray  # B_ii(q0) [kg m²], (n,)
    effort_limits: np.ndarray  # [N m], (n,)
    trials: list[PidTrial] = field(default_factory=list)

    def table(self) -> str:
        """The grid as a text table."""
        lines = [" ω [rad/s]   RMS [mm]   peak [mm]   max|τ|/limit   ρ(delay)   feasible"]
        for trial in self.trials:
            mark = "  <- chosen" if trial.bandwidth_rad_s == self.bandwidth_rad_s else ""
            lines.append(
                f"{trial.bandwidth_rad_s:9.1f}   {1e3 * trial.rms_position_error_m:8.4f}   "
                f"{1e3 * trial.peak_position_error_m:9.4f}   {trial.torque_ratio:12.3f}   "
                f"{trial.spectral_radius:8.5f}   {str(trial.feasible):>8}{mark}"
            )
        return "\n".join(lines)


def _round(values: np.ndarray, digits: int = 3) -> np.ndarray:
    return np.array([float(f"{value:.{digits}g}") for value in values])


def _simulated_arm(builder: DiagramBuilder, time_step: float, p_FE_F, payload: PayloadConfig | None,
                   arm: Arm):
    plant, _ = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=time_step, use_sampled_output_ports=False), builder
    )
    arm.add_to(plant)
    add_end_effector_frame(plant, p_FE_F, arm=arm)
    if payload is not None:
        add_flange_payload(plant, payload, arm=arm)
    plant.Finalize()
    return plant


def tracking_run(kp: np.ndarray, ki: np.ndarray, kd: np.ndarray, q_reference: JointReference,
                 trajectory, dynamics: ArmDynamics, q0: np.ndarray, duration_s: float,
                 time_step: float = 1e-3, p_FE_F=DEFAULT_P_FE_F,
                 plant_payload: PayloadConfig | None = None, arm: Arm | None = None,
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Closed loop of the PID on the discrete arm (None: the default arm); returns
    (t [s], ‖p_d − p_e‖ [m], τ [N m]).

    `dynamics` (kinematics of the simulated arm) gives p_e from the logged q.
    """
    builder = DiagramBuilder()
    plant = _simulated_arm(builder, time_step, p_FE_F, plant_payload, arm or default_arm())
    controller = builder.AddNamedSystem("controller", make_joint_pid_diagram(kp, ki, kd, q_reference))
    builder.Connect(plant.get_state_output_port(), controller.GetInputPort("estimated_state"))
    builder.Connect(controller.GetOutputPort("tau"), plant.get_actuation_input_port())
    state_log = LogVectorOutput(plant.get_state_output_port(), builder, time_step)
    tau_log = LogVectorOutput(controller.GetOutputPort("tau"), builder, time_step)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    plant.SetPositions(plant.GetMyMutableContextFromRoot(context), q0)
    simulator.Initialize()
    try:
        simulator.AdvanceTo(duration_s)
    except RuntimeError:  # an unstable loop can make the plant's solver fail
        pass
    states = state_log.FindLog(context)
    t = states.sample_times()
    q = states.data()[: plant.num_positions()].T
    tau = tau_log.FindLog(context).data().T[: len(t)]
    error = np.full(len(t), np.inf)
    for k in range(len(t)):
        if np.all(np.isfinite(q[k])):
            error[k] = np.linalg.norm(trajectory.sample(t[k]).p_WE - dynamics.pose(q[k]).translation())
    if t[-1] < duration_s - 0.5 * time_step:
        error = np.append(error, np.inf)
        t = np.append(t, duration_s)
        tau = np.vstack((tau, np.full((1, tau.shape[1]), np.inf)))
    return t, error, tau


def tune_joint_pid(arm: Arm | None = None, q0=None, p_FE_F=DEFAULT_P_FE_F,
                   bandwidths=DEFAULT_BANDWIDTHS_RAD_S,
                   trajectory_config: WaypointTrajectoryConfig | None = None,
                   reference_config: JointReferenceConfig | None = None,
                   time_step: float = 1e-3, metrics_start_s: float = 1.0,
                   torque_margin: float = 0.9, delay_steps: int = 2,
                   rms_tolerance: float = 0.1, verbose: bool = False) -> PidTuningResult:
    """Runs the procedure of the module docstring and returns the chosen gains and the grid.

    `arm` None is the default arm; `q0` None is the arm's default posture [rad].
    Raises ValueError if no bandwidth of the grid is feasible.
    """
    arm = arm or default_arm()
    q0 = arm.default_posture() if q0 is None else np.asarray(q0, float)
    model, frame_E = make_arm_model_plant(p_FE_F, arm=arm)
    dynamics = ArmDynamics(model, frame_E)
    B = dynamics.mass_matrix(q0)
    G = gravity_stiffness(dynamics, q0)
    inertia = np.diag(B).copy()
    effort = np.array([model.get_joint_actuator(index).effort_limit()
                       for index in model.GetJointActuatorIndices()])
    trajectory = WaypointPoseTrajectory(trajectory_config or tuning_trajectory_config(),
                                        dynamics.pose(q0))
    duration = trajectory.end_time() + 0.5
    reference = make_joint_reference(trajectory, dynamics, q0, q0,
                                     reference_config or JointReferenceConfig(), duration)

    trials = []
    for bandwidth in bandwidths:
        kp, ki, kd = (_round(gain) for gain in pole_placement_gains(inertia, bandwidth))
        t, error, tau = tracking_run(kp, ki, kd, reference, trajectory, dynamics, q0, duration,
                                     time_step, p_FE_F, arm=arm)
        window = t >= metrics_start_s
        rms = float(np.sqrt(np.mean(error[window] ** 2)))
        peak = float(np.max(error[window]))
        torque_ratio = float(np.max(np.abs(tau) / effort)) if np.all(np.isfinite(tau)) else np.inf
        radius = sampled_loop_spectral_radius(B, kp, ki, kd, time_step, delay_steps, G)
        feasible = bool(np.isfinite(rms) and torque_ratio <= torque_margin and radius < 1.0)
        trials.append(PidTrial(float(bandwidth), kp, ki, kd, rms, peak, torque_ratio, radius, feasible))
        if verbose:
            print(f"  ω = {bandwidth:6.1f} rad/s: RMS {1e3 * rms:.4f} mm, peak {1e3 * peak:.4f} mm, "
                  f"max|τ|/limit {torque_ratio:.3f}, ρ = {radius:.5f}, feasible = {feasible}",
                  flush=True)
    feasible = [trial for trial in trials if trial.feasible]
    if not feasible:
        raise ValueError(f"no bandwidth in {list(bandwidths)} rad/s is feasible (torque or stability)")
    best = min(trial.rms_position_error_m for trial in feasible)
    chosen = min((trial for trial in feasible if trial.rms_position_error_m <= (1 + rms_tolerance) * best),
                 key=lambda trial: trial.bandwidth_rad_s)
    return PidTuningResult(chosen.bandwidth_rad_s, chosen.kp, chosen.ki, chosen.kd, inertia, effort,
                           trials)


def main(argv: list[str] | None = None) -> int:
    """Prints the tuning grid and the chosen gains as JointPidConfig lines."""
    parser = argparse.ArgumentParser(prog="python -m nsimp_drake.experiments.pid_tuning", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--bandwidths", type=float, nargs="+", default=list(DEFAULT_BANDWIDTHS_RAD_S),
                        help="grid of ω [rad/s]")
    parser.add_argument("--delay-steps", type=int, default=2,
                        help="extra periods of delay the stability check must survive")
    parser.add_argument("--arm", choices=list(PRESETS), default=next(iter(PRESETS)),
                        help="which of the project's arms to tune")
    args = parser.parse_args(argv)
    arm = load_arm(ArmPreset(name=args.arm))
    print(f"arm {arm.name}, q0 = {arm.default_posture().tolist()} rad")
    result = tune_joint_pid(arm, bandwidths=args.bandwidths, delay_steps=args.delay_steps,
                            verbose=True)
    print(f"\nB_ii(q0) [kg m²] = {np.round(result.inertia, 4).tolist()}")
    print(f"effort limits [N m] = {result.effort_limits.tolist()}\n")
    print(result.table())
    print(f"\nchosen ω = {result.bandwidth_rad_s:g} rad/s")
    print(f"TUNED_PID_BANDWIDTH_RAD_S = {result.bandwidth_rad_s}")
    for name in ("kp", "ki", "kd"):
        print(f"TUNED_PID_{name.upper()} = {[float(f'{v:.3g}') for v in getattr(result, name)]}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
