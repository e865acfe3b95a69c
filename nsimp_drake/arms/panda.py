"""The Franka Emika Panda: the project's model file and the numbers that go with the arm.

Everything here is data about this one arm; sources of the model's numbers are in
`models/README.md`. Scenarios choose it with `arm: !ArmPreset {name: panda}`: `ARM`.
"""

from nsimp_drake.arms.arm import ArmData

MODEL_URL = "package://nsimp_models/panda/panda.urdf"
BASE_LINK = "panda_link0"
FLANGE_FRAME = "panda_link8"
NUM_JOINTS = 7

# Franka's "ready" pose (as in Franka's own examples): within every limit (q = 0 is not:
# q4 ≤ −0.0698 rad), elbow up, hand pointing down, the flange Jacobian well conditioned
# (σ_min = 0.22) [rad].
DEFAULT_Q0 = (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785)

# Bodies whose origins lie on the shoulder (axes 1 and 2 meet), the elbow (on axis 4) and
# the wrist (axes 5 and 6 meet): the elbow swings out of their plane in the null space.
SHOULDER_BODY = "panda_link2"
ELBOW_BODY = "panda_link4"
WRIST_BODY = "panda_link6"
# The point of the elbow that pushes and collisions act on, in ELBOW_BODY's frame [m]:
# on the forearm's axis (axis 5), 0.1 m from the elbow.
ELBOW_PUSH_POINT = (-0.0825, 0.1, 0.0)

# Joint friction, OUR ESTIMATES (no identified values are used): f_c of the order the
# identification literature reports for this arm's joints (a few tenths of a N m to about
# 1 N m), f_v small. They keep h (f_v + f_c / v_s) / I_j ≤ 0.27 with the model's reflected
# rotor inertias I_j (0.2, 0.05 kg m²), h = 1 ms and v_s = 0.03 rad/s (see
# plant.effects_config). f_v [N m s/rad] and f_c [N m] per joint.
FRICTION_VISCOUS = (0.3, 0.3, 0.3, 0.3, 0.1, 0.1, 0.1)
FRICTION_COULOMB = (0.8, 0.8, 0.8, 0.8, 0.4, 0.4, 0.4)

# Joint PID gains from `python -m nsimp_drake.experiments.pid_tuning --arm panda` (see its
# docstring): a triple pole at −ω on B_ii(DEFAULT_Q0) incl. reflected rotor inertia
# (0.661, 1.645, 1.079, 0.989, 0.078, 0.083, 0.055 kg m²), kp = 3 B_ii ω², kd = 3 B_ii ω,
# ki = B_ii ω³ (3 significant digits). On the 4-move tracking run of the grid
# {10, 15, 20, 30, 40, 60, 80, 120} rad/s, every ω up to 80 keeps the commanded torque at
# 26 % of the limits and the coupled sampled loop stable with 2 periods of delay; 120 fails
# that (ρ = 1.117). So ω = 80 rad/s, the most accurate feasible one: RMS 0.014 mm, peak
# 0.032 mm (40 rad/s: 0.110 mm). The lighter arm takes twice the iiwa's bandwidth.
TUNED_PID_BANDWIDTH_RAD_S = 80.0
TUNED_PID_KP = (1.27e4, 3.16e4, 2.07e4, 1.90e4, 1490.0, 1590.0, 1050.0)
TUNED_PID_KI = (3.39e5, 8.42e5, 5.53e5, 5.06e5, 3.99e4, 4.23e4, 2.81e4)
TUNED_PID_KD = (159.0, 395.0, 259.0, 237.0, 18.7, 19.8, 13.2)

ARM = ArmData(
    name="panda", model=MODEL_URL, base_frame=BASE_LINK, flange_frame=FLANGE_FRAME,
    elbow_body=ELBOW_BODY, elbow_push_point=ELBOW_PUSH_POINT, shoulder_body=SHOULDER_BODY,
    wrist_body=WRIST_BODY, default_q0=DEFAULT_Q0, friction_viscous=FRICTION_VISCOUS,
    friction_coulomb=FRICTION_COULOMB, pid_kp=TUNED_PID_KP, pid_ki=TUNED_PID_KI,
    pid_kd=TUNED_PID_KD)
"""The Panda as a scenario's arm."""
