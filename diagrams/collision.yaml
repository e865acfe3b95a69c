# A collision on the elbow while the hand holds its pose: a 150 N, 0.1 s force pulse
# on link 4, sideways, with a 2 kg payload the controller does not know. 150 N is the
# quasi-static contact force that ISO/TS 15066 (Table A.2) allows on a person's upper
# arm, so a collaborative arm must expect hits of this size. The momentum observer picks
# the force up within a few milliseconds; the null space gives way and the hand returns.
# Any arm: it starts from the arm's default posture (q0 left out) and the pulse acts on the
# arm's elbow body at its push point (body and p_BoBq_B left out); on the iiwa 14 (the
# default arm) that is iiwa_link_4 at [0, 0.1, 0] m, from q0 = [0, 0.6, 0, -1.4, 0, 1.1, 0].
name: collision
duration_s: 5.0
metrics_start_s: 0.5
plant:
  payload: {mass_kg: 2.0}
trajectory: !HoldPoseConfig {}
disturbances:
  - !ForcePulse
    name: collision_link4
    force_W: [0.0, 150.0, 0.0]
    start_s: 2.0
    duration_s: 0.1
