# A position-only task (m = 3) on the iiwa 14: the hand's position tracks the seed
# benchmark's 3-D path (two laps at 1.7 s per move) while its orientation is free, so the
# arm has r = 4 spare degrees of freedom, all under the null-space impedance (K_q, D_q
# toward q0). The waypoints' orientation offsets are ignored: nothing tracks them.
# metrics.json reports rms_orientation_error_rad: null (there is no orientation error) and
# orientation_drift_rad, how far the hand turned from its start; the orientation plot and
# the replay show the same drift (a target sphere, and the hand's triad beside a faint one
# at its start orientation). A 50 N pulse hits the elbow at t = 6 s.
name: position_only
duration_s: 25.5
metrics_start_s: 1.0
q0: [0.0, 0.4, 0.0, -1.6, 0.0, 1.0, 0.0]
p_FE_F: [0.0, 0.0, 0.1]
controller: !NullSpaceImpedanceConfig
  task_dimension: 3
  estimator: momentum
trajectory: !WaypointTrajectoryConfig
  segment_duration_s: 1.7
  start_hold_s: 0.5
  laps: 2
disturbances:
  - !ForcePulse
    name: collision_elbow
    force_W: [0.0, 50.0, 0.0]
    start_s: 6.0
    duration_s: 0.1
