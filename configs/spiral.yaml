# annloc experiment spiral: every config key at the value the experiment uses
# (src/annloc/experiments/spiral_experiment.cc reads them). `--config FILE` and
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
starts: 60
max_time_s: 120
consecutive: 5
figure_runs: 4
compare_features: ranges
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
  starts: 20
  max_time_s: 60
