# 1000 random collisions under the comparison's realistic plant (mass errors, friction,
# torque limits, a one-step delay and sensor noise), on the null-space impedance
# controller with the article's gains: half while the hand holds still, half while it
# tracks the seed benchmark's path. Each hit lands on a random link of the arm, at a
# random point of its surface, pushing inward within 30 degrees of the surface normal,
# with 50-150 N (150 N is what ISO/TS 15066 allows on an upper arm) for 20-200 ms. Each
# run also draws the payload the controller does not know (0-2 kg) and the seeds of the
# mass errors and of the noise. Run k uses seed 1000 + k and is reproduced from it.
#   nsimp-drake sweep diagrams/collision_campaign.yaml --out runs/collision_campaign
name: collision_campaign
bases:
  - comparison: seed_comparison.yaml
    variant: nsimp
    condition: realistic
    task: collision
    duration_s: 5.0
    label: hold
  - comparison: seed_comparison.yaml
    variant: nsimp
    condition: realistic
    task: tracking
    duration_s: 6.0
    label: track
runs: !RandomCollisions
  count: 1000
  seed: 1000
  force_N: [50.0, 150.0]
  duration_s: [0.02, 0.2]
  start_s: [1.5, 3.5]
  cone_deg: 30.0
  payload_kg: [0.0, 2.0]
batch_size: 5
workers: 2
