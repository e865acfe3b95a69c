# A 10 ms, 200 N hit on the elbow (link 4) while the hand holds still: a sharp step in the
# external torque. The momentum observer picks it up within a few steps and the law's torque
# jumps by up to 13 N m per 1 ms step. The torque-rate limit (controller.limits) keeps every
# joint's command within 1 N m per step, the limit of franka_ros' example controllers (the
# default, 100 × each effort limit per second, would not act here), and nothing trips.
name: torque_step
duration_s: 3.0
metrics_start_s: 0.5
q0: [0.0, 0.6, 0.0, -1.4, 0.0, 1.1, 0.0]
controller: !NullSpaceImpedanceConfig
  limits: {torque_rate_Nm_s: [1000.0]}
trajectory: !HoldPoseConfig {}
disturbances:
  - !ForcePulse
    name: hit_link4
    body: iiwa_link_4
    p_BoBq_B: [0.0, 0.1, 0.0]
    force_W: [0.0, 200.0, 0.0]
    start_s: 1.0
    duration_s: 0.01
