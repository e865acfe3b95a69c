# A path to the elbow-straight reach limit and back. The hand moves 0.1 m along the
# shoulder-wrist line, to the pose the arm has at q = [0.3, 0.6, 0.2, 0, -0.3, 1.1, 0.2], with
# the elbow straight (q4 = 0): the edge of the workspace, where J loses rank. It stays there
# 2.5 s and comes back. Near the edge the damped law takes over (controller.singularity):
# the hand lags behind its target instead of being thrown, and catches up on the way back.
# The singularity-margin check would refuse this path before simulating; it is turned off
# here to show that behaviour.
name: singular_path
duration_s: 10.0
metrics_start_s: 0.5
q0: [0.1882, 0.1158, 0.1359, -0.9966, -0.2045, 0.5959, 0.3119]
trajectory: !WaypointTrajectoryConfig
  waypoints:
    - {position_offset_W: [0.053841, 0.016553, 0.082447], rpy_offset_W: [0.000283, -0.000948, 0.000136]}
    - {position_offset_W: [0.053841, 0.016553, 0.082447], rpy_offset_W: [0.000283, -0.000948, 0.000136]}
  segment_duration_s: 2.5
  start_hold_s: 0.5
  laps: 1
checks:
  singularity_margin: 0.0
