"""The KUKA LBR iiwa 14 R820: the project's model file and the numbers that go with the arm.

Everything here is data about this one arm. Code elsewhere reads it from here, so that
no other module names an iiwa link or an iiwa number. Sources are in `models/README.md`.
Scenarios choose it with `arm: !ArmPreset {name: iiwa14}` (the default): `ARM`.
"""

from nsimp_drake.arms.arm import ArmData

MODEL_URL = "package://nsimp_models/iiwa14/iiwa14.urdf"
BASE_LINK = "iiwa_link_0"
FLANGE_FRAME = "iiwa_link_ee"
NUM_JOINTS = 7

# A comfortable posture: elbow bent, hand pointing down, away from every limit [rad].
DEFAULT_Q0 = (0.0, 0.6, 0.0, -1.4, 0.0, 1.1, 0.0)

# Bodies whose origins lie on the shoulder (axes 1 and 2 meet), elbow (axis 4) and wrist
# (axis 6): the plane through them is the one the elbow swings out of in the null space.
SHOULDER_BODY = "iiwa_link_2"
ELBOW_BODY = "iiwa_link_4"
WRIST_BODY = "iiwa_link_6"
# The point of the elbow that pushes and collisions act on, in ELBOW_BODY's frame [m]
# (on the link's axis, 0.1 m from the elbow joint).
ELBOW_PUSH_POINT = (0.0, 0.1, 0.0)

# Joint friction, OUR ESTIMATES of the published order of magnitude for harmonic-drive
# lightweight arms (see plant.effects_config): f_c ≈ 0.6–1.25 % of each axis' effort limit,
# f_v of the same order in N m s/rad. With the reflected rotor inertias (0.3072 … 0.0512
# kg m²), h = 1 ms and v_s = 0.03 rad/s, h (f_v + f_c / v_s) / I_j ≤ 0.33 on every axis.
# f_v [N m s/rad] and f_c [N m] per joint.
FRICTION_VISCOUS = (1.0, 1.0, 0.8, 0.8, 0.5, 0.3, 0.3)
FRICTION_COULOMB = (2.0, 2.0, 1.5, 1.5, 1.0, 0.5, 0.5)

# Joint PID gains from `python -m nsimp_drake.experiments.pid_tuning` (see its docstring):
# a triple pole at −ω on B_ii(DEFAULT_Q0) incl. reflected rotor inertia, kp = 3 B_ii ω²,
# kd = 3 B_ii ω, ki = B_ii ω³ (3 significant digits). ω = 40 rad/s is the most accurate
# feasible ω of the grid {10, 15, 20, 30, 40, 60, 80, 120} rad/s on a 4-move tracking run
# (torque ≤ 90 % of the effort limits, and the coupled sampled loop stable with 2 periods
# of delay, which ω ≥ 60 fails; tracking alone would keep improving, to 0.011 mm at 80
# rad/s, and at 120 rad/s the undelayed run chatters against the torque limits). Measured
# there: RMS 0.084 mm, peak 0.16 mm, max |τ| 22 % of the limits.
TUNED_PID_BANDWIDTH_RAD_S = 40.0
TUNED_PID_KP = (1.31e4, 1.72e4, 4.93e3, 4.87e3, 595.0, 327.0, 251.0)
TUNED_PID_KI = (1.75e5, 2.29e5, 6.58e4, 6.49e4, 7.94e3, 4.35e3, 3.34e3)
TUNED_PID_KD = (329.0, 430.0, 123.0, 122.0, 14.9, 8.17, 6.26)

ARM = ArmData(
    name="iiwa14", model=MODEL_URL, base_frame=BASE_LINK, flange_frame=FLANGE_FRAME,
    elbow_body=ELBOW_BODY, elbow_push_point=ELBOW_PUSH_POINT, shoulder_body=SHOULDER_BODY,
    wrist_body=WRIST_BODY, default_q0=DEFAULT_Q0, friction_viscous=FRICTION_VISCOUS,
    friction_coulomb=FRICTION_COULOMB, pid_kp=TUNED_PID_KP, pid_ki=TUNED_PID_KI,
    pid_kd=TUNED_PID_KD)
"""The iiwa 14 as a scenario's arm."""
