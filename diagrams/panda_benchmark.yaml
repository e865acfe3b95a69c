# The seed benchmark's task on the Franka Emika Panda: the hand tracks the same 3-D
# rest-to-rest path (six waypoints within +-0.2 m of the start, two laps at 1.7 s per
# move, peak 0.33 m/s, corners turning by 66-117 deg, orientation changes of 0.2-0.4 rad)
# under the article's gain table, then holds still. It starts from Franka's "ready" pose
# (the arm's default posture), which the path needs no scaling from: along it the joints
# stay within 55 % of the Panda's speed limits and 0.5 rad of its position limits
# (tests/test_scenarios.py checks both). A 1 kg payload on the flange is unknown to the
# controller's model (a third of the Panda's 3 kg rated payload), and a 50 N collision
# pulse of 0.1 s hits the elbow link (panda_link4) in mid-motion.
name: panda_benchmark
duration_s: 25.5
metrics_start_s: 1.0
arm: !ArmPreset {name: panda}
q0: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
p_FE_F: [0.0, 0.0, 0.1]
plant:
  time_step_s: 0.001
  payload: {mass_kg: 1.0, p_FCom_F: [0.0, 0.0, 0.05]}
controller:
  period_s: 0.001
  task_dimension: 6
  estimator: momentum
trajectory: !WaypointTrajectoryConfig
  segment_duration_s: 1.7
  start_hold_s: 0.5
  laps: 2
disturbances:
  - !ForcePulse
    name: collision_elbow
    body: panda_link4
    force_W: [0.0, 50.0, 0.0]
    start_s: 6.0
    duration_s: 0.1
