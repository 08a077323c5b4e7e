# annloc experiment pathfinding: every config key at the value the experiment uses
# (src/annloc/experiments/pathfinding_experiment.cc reads them). `--config FILE` and
# `--set key=value` go over it; 'quick' holds the values of --quick runs; ~
# is a value derived as its comment says.
per_room: 1000
headings: 1
test_per_room: 200
test_headings: 2
classifier:
  output: softmax
  features: shape
  fourier_terms: 16
  unknown_threshold: 0.8
  hidden: [32]
  hidden_activation: SIGMOID_SYMMETRIC
  output_activation: SOFTMAX
  hidden_steepness: 0.5
  output_steepness: 0.5
  init: nguyen-widrow
  algorithm: rprop
  epochs: 300
  batch_size: 0
  adam_learning_rate: 0.001
  keep_best: false
  seed_offset: 0
  threads: ~  # --threads
train_poses: 3000
door_fraction: 0.5
dagger_rounds: 5
dagger_runs: 100
dagger_epochs: 100
dagger_time_s: 60
dagger_every: 4
dagger_rprop_delta_zero: 0.005
pairs: 60
max_time_s: 120
consecutive: 10
figure_runs: 6
network:
  hidden: [96]
  hidden_activation: SIGMOID_SYMMETRIC
  output_activation: SOFTMAX
  hidden_steepness: 0.5
  output_steepness: 0.5
  init: nguyen-widrow
  algorithm: rprop
  epochs: 200
  batch_size: 0
  adam_learning_rate: 0.001
  keep_best: false
  seed_offset: 0
  threads: ~  # --threads
steering:
  sectors: 60
  frame: walls
  edges: true
  bins: 16
  lookahead_m: 0.4
  planner_margin_m: 0.1
  preferred_clearance_m: 0.6
  clearance_weight: 2
  goal_depth_m: 0.5
  max_speed: 0.4
  max_omega: 1.2
  heading_gain: 2
  turn_in_place_deg: 70
  mode_hysteresis: 0.5
  smoothing: 0.9
  safety: true
  safety_margin_m: 0.04
  safety_horizon_s: 0.8
spiral:
  linear_speed: 0.3
  start_radius: 0.3
  spacing: 0.5
  max_radius: 6
  lookahead: 0.5
  side_margin: 0.1
  avoid_angular_speed: 1

quick:
  per_room: 300
  test_per_room: 60
  classifier:
    epochs: 150
  train_poses: 1000
  dagger_rounds: 2
  dagger_runs: 30
  dagger_epochs: 40
  dagger_time_s: 40
  pairs: 20
  max_time_s: 60
  network:
    hidden: [64]
    epochs: 80
