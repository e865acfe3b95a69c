# A path that drives joint 1 toward its limit (+170 deg = 2.967 rad). The arm starts with
# q1 = 2.55 rad and the hand turns 0.48 rad about the base's vertical axis, stays there 3 s
# and turns back. Followed with the null space held at the start posture, q1 would come
# within 0.05 rad of its limit; the joint-limit avoidance (controller.limits, on by default)
# swings the elbow through the null space instead, which moves joints 1 and 3 against each
# other and leaves the hand where it is. `--set "controller: {limits: {joint_limit_avoidance:
# false}}"` shows the path without it.
name: joint_limits
duration_s: 11.0
metrics_start_s: 0.5
q0: [2.55, 0.6, 0.0, -1.4, 0.0, 1.1, 0.0]
trajectory: !WaypointTrajectoryConfig
  waypoints:
    - {position_offset_W: [-0.099917, -0.272375, 0.0], rpy_offset_W: [0.0, 0.0, 0.48]}
    - {position_offset_W: [-0.099917, -0.272375, 0.0], rpy_offset_W: [0.0, 0.0, 0.48]}
  segment_duration_s: 3.0
  start_hold_s: 0.5
  laps: 1
