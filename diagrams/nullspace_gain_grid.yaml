# The null-space stiffness K_q against its damping D_q under the pure null-space push of
# nullspace_push.yaml (the elbow is pushed through the null space for 2.5 s while the hand
# holds still). The hand should not move whatever the gains; the elbow gives way more as
# K_q falls, and swings more as D_q falls.
#   nsimp-drake sweep diagrams/nullspace_gain_grid.yaml --out runs/nullspace_gain_grid
name: nullspace_gain_grid
bases:
  - scenario: nullspace_push.yaml
    label: push
runs: !Grid
  axes:
    - {field: controller.gains.K_q, values: [5.0, 10.0, 20.0, 40.0, 80.0, 160.0]}
    - {field: controller.gains.D_q, values: [2.5, 5.0, 10.0, 20.0, 40.0]}
batch_size: 3
workers: 2
