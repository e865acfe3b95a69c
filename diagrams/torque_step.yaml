# A 10 ms, 200 N hit on the elbow (link 4) while the hand holds still: a sharp step in the
# external torque. The momentum observer picks it up within a few steps and the torque
# command follows; the torque-rate limit (controller.limits) keeps every joint's command
# from changing by more than its limit per 1 ms step, and nothing trips.
name: torque_step
duration_s: 3.0
metrics_start_s: 0.5
q0: [0.0, 0.6, 0.0, -1.4, 0.0, 1.1, 0.0]
trajectory: !HoldPoseConfig {}
disturbances:
  - !ForcePulse
    name: hit_link4
    body: iiwa_link_4
    p_BoBq_B: [0.0, 0.1, 0.0]
    force_W: [0.0, 200.0, 0.0]
    start_s: 1.0
    duration_s: 0.01
