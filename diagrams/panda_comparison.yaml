# The comparison of seed_comparison.yaml on the Franka Emika Panda: every controller on the
# same three tasks (the seed benchmark's path on the Panda, a 150 N collision on the elbow
# while holding still, and a pure null-space push), in a nominal and a realistic plant.
# `arm:` puts every run on the Panda: collision.yaml and nullspace_push.yaml start from the
# arm's default posture and hit its elbow; the joint PID's gains are the Panda's, from the
# tuning tool (python -m nsimp_drake.experiments.pid_tuning --arm panda: w = 80 rad/s), and
# the friction of the realistic plant is the Panda's estimate.
name: panda_comparison
arm: !ArmPreset {name: panda}
tracking_scenario: panda_benchmark.yaml
tracking_duration_s: 25.5
collision_scenario: collision.yaml
push_scenario: nullspace_push.yaml
workers: 2
variants:
  - name: pid
    label: joint PID
    controller: !JointPidConfig {}
  - name: inverse_dynamics
    label: joint inverse dynamics
    controller: !JointInverseDynamicsConfig {}
  - name: cartesian_impedance
    label: Cartesian impedance, static projection
    controller: !CartesianImpedanceConfig {}
  - name: nsimp_literal
    label: "null-space impedance, seed's estimator"
    controller: !NullSpaceImpedanceConfig {estimator: literal}
  - name: nsimp_off
    label: null-space impedance, no estimator
    controller: !NullSpaceImpedanceConfig {estimator: "off"}
  - name: nsimp
    label: null-space impedance (article gains)
    controller: !NullSpaceImpedanceConfig {estimator: momentum}
  # The same law with its task loop placed at the PID's tuned bandwidth on the Panda,
  # w = 80 rad/s (critically damped: K = w^2, D = 2 w), the estimator and null space as in
  # the article.
  - name: nsimp_matched
    label: null-space impedance (PID bandwidth)
    controller: !NullSpaceImpedanceConfig
      estimator: momentum
      gains: {K_p: [6400.0], K_o: [6400.0], D_p: [160.0], D_o: [160.0]}
conditions:
  - name: nominal
  # The realistic plant: a 1 kg payload no controller knows (as in panda_benchmark.yaml)
  # and every plant effect on.
  - name: realistic
    payload: {mass_kg: 1.0, p_FCom_F: [0.0, 0.0, 0.05]}
    plant_effects:
      mass_perturbation: {enabled: true, fraction: 0.1, seed: 0}
      friction: {enabled: true}
      torque_limits: {enabled: true}
      delay: {enabled: true, steps: 1}
      noise: {enabled: true, seed: 1}
