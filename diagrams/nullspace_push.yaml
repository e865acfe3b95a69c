# Push the elbow through the null space and watch the hand stay put: the plant
# receives the pure null-space generalized force B Z w (no task-space effect), the
# hand holds its pose, and the elbow swings against the null-space spring K_q.
# Any arm: it starts from the arm's default posture (q0 left out).
name: nullspace_push
duration_s: 6.0
metrics_start_s: 0.5
trajectory: !HoldPoseConfig {}
disturbances:
  - !NullSpaceTorque
    name: elbow_push
    acceleration: [12.0]
    start_s: 1.5
    duration_s: 2.5
    ramp_s: 0.3
